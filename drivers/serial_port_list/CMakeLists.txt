# calstand_serial_port_list: libserialport's port enumeration, for standd and standctl alike.
calstand_library(calstand_serial_port_list DEPS calstand_common PkgConfig::SERIALPORT)
