// EXPECT_CONTAINS(text, part): a substring check whose failure prints both strings (gmock is not linked).
#pragma once

#include <gtest/gtest.h>
#include <string>

namespace rubble::testing {

inline ::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

} // namespace rubble::testing

#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(::rubble::testing::Contains((text), (part)))
#define EXPECT_NOT_CONTAINS(text, part) EXPECT_FALSE(::rubble::testing::Contains((text), (part)))
