#pragma once
// The LocatedError that parse_plan raises for a plan text, or a test failure if it accepts it.
#include <gtest/gtest.h>

#include <string>

#include "common/located_error.hpp"
#include "planning/plan.hpp"

inline calstand::LocatedError plan_error_of(const std::string& text) {
  try {
    calstand::plans::parse_plan(text, "p.toml");
  } catch (const calstand::LocatedError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return calstand::LocatedError("", 0, "", "");
}
