# One folder a module; each registers its GoogleTest executables with calstand_test().
foreach(dir common calibration noise protocol formats config plans stand drivers sim daemon lab http tools docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# The Debian package and the install layout (issue 12): tests/packaging/.
add_subdirectory(packaging)
