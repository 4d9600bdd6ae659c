// main() of every test binary: GoogleTest, with UMBRA_BIN and UMBRA_SHARED_DATA defaulting to the built
// `umbra` and ../shared/data (compiled in), so a test binary run by hand finds them as ctest does.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("UMBRA_BIN", UMBRA_DEFAULT_BIN, /*overwrite=*/0);
  setenv("UMBRA_SHARED_DATA", UMBRA_DEFAULT_SHARED_DATA, /*overwrite=*/0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
