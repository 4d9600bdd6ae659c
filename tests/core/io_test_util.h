// Shared by the core file-format tests: the one-line error check and file truncation.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "core/status.h"

namespace umbra::testing {

// `s` failed with one line naming `file` (and containing `words`).
inline void ExpectOneLineNaming(const Status& s, const std::string& file, const std::string& words = "") {
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(file), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(words), std::string::npos) << s.message();
  EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
}

// Writes the first `fraction` of the bytes of `from` to `to`.
inline void Truncate(const std::string& from, const std::string& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(to, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * fraction));
}

}  // namespace umbra::testing
