// NPY float64 round trips against numpy itself (/usr/bin/python3 with python3-numpy): numpy
// writes, we read; we write, numpy reads and checks values, shape and dtype bit for bit.
// Bad headers must give a LocatedError naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "common/located_error.hpp"
#include "formats/npy.hpp"
#include "tests/noise/numpy_script.hpp"

namespace fs = std::filesystem;
using calstand::LocatedError;
using namespace calstand::formats;

namespace {

fs::path npy_dir() { return calstand::noise_test::scratch_dir("npy"); }

int run_python(const std::string& code) {
  return calstand::noise_test::run_python(npy_dir(), code);
}

// The values numpy writes below: a deterministic function of (i, j) that uses the full
// mantissa, so a byte-order or layout mistake cannot pass.
double value(std::size_t i, std::size_t j) {
  return std::sin(0.37 * static_cast<double>(i) + 1.1 * static_cast<double>(j)) * 1e3 +
         static_cast<double>(j);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Npy, ReadsWhatNumpyWrites) {
  const fs::path p = npy_dir() / "from_numpy.npy";
  ASSERT_EQ(run_python("import numpy as np\n"
                       "i = np.arange(1001)[:, None]; j = np.arange(7)[None, :]\n"
                       "a = np.sin(0.37*i + 1.1*j)*1e3 + j\n"
                       "np.save('" +
                       p.string() + "', a)\n"),
            0);
  const NpyArray a = read_npy_f64_file(p.string());
  ASSERT_EQ(a.shape.size(), 2u);
  EXPECT_EQ(a.rows(), 1001u);
  EXPECT_EQ(a.cols(), 7u);
  // numpy's sin and libm's may differ in the last ulp: compare to 1e-12 relative.
  for (std::size_t i = 0; i < a.rows(); ++i)
    for (std::size_t j = 0; j < 7; ++j)
      ASSERT_NEAR(a.at(i, j), value(i, j), 1e-12 * 1e3) << i << "," << j;

  const MappedNpy m(p.string());
  ASSERT_EQ(m.rows(), 1001u);
  ASSERT_EQ(m.cols(), 7u);
  for (std::size_t k = 0; k < a.data.size(); ++k) ASSERT_EQ(m.data()[k], a.data[k]);
}

TEST(Npy, NumpyReadsWhatWeWriteAndHeaderIsByteIdentical) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::size_t rows = 513, cols = 7;
  std::vector<double> d(rows * cols);
  for (double& x : d) x = n(rng);
  const fs::path ours = npy_dir() / "ours.npy";
  write_npy_f64_file(ours.string(), d.data(), rows, cols);
  // Dump the same values as text with full precision for numpy to compare against.
  const fs::path txt = npy_dir() / "ours.txt";
  {
    std::ofstream t(txt);
    t.precision(17);
    for (double x : d) t << x << "\n";
  }
  const fs::path theirs = npy_dir() / "theirs.npy";
  ASSERT_EQ(run_python("import numpy as np, sys\n"
                       "a = np.load('" +
                       ours.string() +
                       "')\n"
                       "assert a.dtype == np.dtype('<f8'), a.dtype\n"
                       "assert a.shape == (513, 7), a.shape\n"
                       "assert a.flags['C_CONTIGUOUS']\n"
                       "b = np.loadtxt('" +
                       txt.string() +
                       "').reshape(513, 7)\n"
                       "assert np.array_equal(a, b), 'values differ'\n"
                       "np.save('" +
                       theirs.string() + "', b)\n"),
            0);
  // numpy's own file of the same array must be byte-identical to ours (header padding too).
  EXPECT_EQ(file_bytes(ours), file_bytes(theirs));
}

TEST(Npy, OneDimensionalAndEmpty) {
  const std::vector<double> v = {1.5, -2.25, 3.0};
  const NpyArray a = decode_npy_f64(encode_npy_f64_1d(v.data(), v.size()), "v.npy");
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{3}));
  EXPECT_EQ(a.data, v);
  const NpyArray e = decode_npy_f64(encode_npy_f64(nullptr, 0, 7), "e.npy");
  EXPECT_EQ(e.rows(), 0u);
  EXPECT_EQ(e.cols(), 7u);
  EXPECT_TRUE(e.data.empty());
}

TEST(Npy, NumpyVersion2AndFloat32Files) {
  const fs::path v2 = npy_dir() / "v2.npy";
  const fs::path f4 = npy_dir() / "f4.npy";
  const fs::path fo = npy_dir() / "fortran.npy";
  const fs::path be = npy_dir() / "be.npy";
  ASSERT_EQ(run_python("import numpy as np\n"
                       "from numpy.lib import format as F\n"
                       "a = np.arange(14, dtype='<f8').reshape(7, 2)\n"
                       "with open('" +
                       v2.string() +
                       "', 'wb') as f: F.write_array(f, a, version=(2, 0))\n"
                       "np.save('" +
                       f4.string() +
                       "', a.astype('<f4'))\n"
                       "np.save('" +
                       fo.string() +
                       "', np.asfortranarray(a))\n"
                       "np.save('" +
                       be.string() + "', a.astype('>f8'))\n"),
            0);
  const NpyArray a = read_npy_f64_file(v2.string());
  EXPECT_EQ(a.rows(), 7u);
  EXPECT_EQ(a.cols(), 2u);
  EXPECT_EQ(a.at(6, 1), 13.0);

  auto expect_error = [](const fs::path& p, const std::string& key) {
    try {
      (void)read_npy_f64_file(p.string());
      ADD_FAILURE() << p << " was accepted";
    } catch (const LocatedError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos) << e.what();
    }
  };
  expect_error(f4, "descr");
  expect_error(fo, "fortran_order");
  expect_error(be, "descr");
}

TEST(Npy, TruncatedAndGarbageInputAreLocatedErrors) {
  const std::vector<double> v(14, 1.0);
  const std::string good = encode_npy_f64(v.data(), 7, 2);
  EXPECT_THROW(decode_npy_f64(good.substr(0, good.size() - 1), "t.npy"), LocatedError);
  EXPECT_THROW(decode_npy_f64(good + "x", "t.npy"), LocatedError);
  EXPECT_THROW(decode_npy_f64(good.substr(0, 40), "t.npy"), LocatedError);
  EXPECT_THROW(decode_npy_f64("", "t.npy"), LocatedError);
  EXPECT_THROW(decode_npy_f64("PK\x03\x04 not npy at all", "t.npy"), LocatedError);
  std::string bad = good;
  bad.replace(bad.find("(7, 2)"), 6, "(7, x)");
  EXPECT_THROW(decode_npy_f64(bad, "t.npy"), LocatedError);
  // A shape whose byte size overflows size_t must not wrap around to a small allocation.
  std::string huge = good;
  huge.replace(huge.find("(7, 2)"), 6, "(99999999999999999,99)");
  EXPECT_THROW(decode_npy_f64(huge, "t.npy"), LocatedError);
  EXPECT_THROW(MappedNpy((npy_dir() / "does_not_exist.npy").string()), LocatedError);
}

TEST(Npy, RandomlyCorruptedHeadersGiveLocatedErrorsNeverCrashes) {
  // 20 000 seeded mutations of a valid file's first 128 bytes (byte values, truncation):
  // each must decode or throw LocatedError — anything else (another exception, a crash,
  // an over-read under ASan) fails. A decoded result must be self-consistent.
  const std::vector<double> v(21, 0.5);
  const std::string good = encode_npy_f64(v.data(), 7, 3);
  std::mt19937_64 rng(12);
  int decoded = 0, rejected = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[rng() % 128] = static_cast<char>(rng() % 256);
    if (rng() % 8 == 0) b.resize(rng() % b.size());
    try {
      const NpyArray a = decode_npy_f64(b, "fuzz.npy");
      std::size_t count = 1;
      for (std::size_t d : a.shape) count *= d;
      ASSERT_EQ(a.data.size(), count);
      ++decoded;
    } catch (const LocatedError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 10000);  // most corruptions hit the magic or the dict
  EXPECT_GT(decoded, 0);       // padding bytes are free to change
}

// The chunked reader standcal allan streams a file with: the same rows as numpy wrote, in any
// chunking, for version 1 and 2 headers; bad files are located errors, as with MappedNpy.
TEST(Npy, FileRowsReadsChunksInOrderAndRefusesBadFiles) {
  const fs::path p = npy_dir() / "rows.npy";
  const fs::path v2 = npy_dir() / "rows_v2.npy";
  ASSERT_EQ(run_python("import numpy as np\n"
                       "from numpy.lib import format as F\n"
                       "i = np.arange(1001)[:, None]; j = np.arange(7)[None, :]\n"
                       "a = np.sin(0.37*i + 1.1*j)*1e3 + j\n"
                       "np.save('" +
                       p.string() +
                       "', a)\n"
                       "with open('" +
                       v2.string() + "', 'wb') as f: F.write_array(f, a, version=(2, 0))\n"),
            0);
  const NpyArray ref = read_npy_f64_file(p.string());
  for (const fs::path& file : {p, v2}) {
    NpyFileRows rows(file.string());
    ASSERT_EQ(rows.rows(), 1001u);
    ASSERT_EQ(rows.cols(), 7u);
    std::size_t at = 0;
    for (std::size_t chunk : {1u, 7u, 300u, 64u, 629u}) {
      const double* d = rows.read(at, chunk);
      for (std::size_t k = 0; k < chunk * 7; ++k) ASSERT_EQ(d[k], ref.data[at * 7 + k]) << file;
      at += chunk;
    }
    EXPECT_EQ(at, 1001u);
    EXPECT_EQ(rows.read(1000, 1)[6], ref.at(1000, 6));  // and again from anywhere
    EXPECT_THROW(rows.read(1000, 2), LocatedError);     // past the end
  }
  const std::string bytes = file_bytes(p);
  const fs::path cut = npy_dir() / "rows_cut.npy";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 8);
  try {
    NpyFileRows bad(cut.string());
    ADD_FAILURE() << "a truncated file was accepted";
  } catch (const LocatedError& e) {
    EXPECT_EQ(e.key(), "data") << e.what();
  }
  const fs::path junk = npy_dir() / "rows_junk.npy";
  std::ofstream(junk, std::ios::binary) << "PK\x03\x04 not npy at all";
  EXPECT_THROW(NpyFileRows(junk.string()), LocatedError);
  EXPECT_THROW(NpyFileRows((npy_dir() / "does_not_exist.npy").string()), LocatedError);
}
