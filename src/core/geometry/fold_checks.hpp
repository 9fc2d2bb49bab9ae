#pragma once
/// @file fold_checks.hpp
/// Private to the fold models (fold_models.cpp, lens_fold.cpp): the parameter checks they share.

#include <string>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

/// Throws ConfigError(key, value, "a positive value") unless value > 0 (NaN included).
inline void requirePositive(const std::string& key, double value) {
  if (!(value > 0.0)) throw ConfigError(key, toText(value), "a positive value");
}

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
