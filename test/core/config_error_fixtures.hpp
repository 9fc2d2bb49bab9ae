#pragma once
/// @file config_error_fixtures.hpp
/// The key a ConfigError names, for tests of validation (one helper instead of a try/catch per test).

#include <string>

#include "inflatable_deployment/core/errors.hpp"

namespace config_error_fixtures {

/// Calls f(); the key of the ConfigError it throws, or "" if it throws none.
template <class F>
std::string configErrorKey(F&& f) {
  try {
    f();
  } catch (const inflatable_deployment::core::ConfigError& e) {
    return e.key();
  }
  return "";
}

}  // namespace config_error_fixtures
