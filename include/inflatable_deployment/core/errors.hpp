#pragma once
/// @file errors.hpp
/// The small exception tree of the core, rooted in std::runtime_error (as tf2 does).

#include <sstream>
#include <stdexcept>
#include <string>

namespace inflatable_deployment {
namespace core {

/// Root of every error the core throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A bad configuration: names the key, the offending value and what was expected.
/// what() is one line: "<key>: got '<value>', expected <expected>".
class ConfigError : public Error {
 public:
  ConfigError(const std::string& key, const std::string& value, const std::string& expected)
      : Error(key + ": got '" + value + "', expected " + expected), key_(key), value_(value), expected_(expected) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string key_;
  std::string value_;
  std::string expected_;
};

/// A numerical failure (NaN, blow-up, step above the stability limit) with its diagnostic.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& what) : Error(what) {}
};

/// Formats any streamable value for a ConfigError message.
template <typename T>
std::string toText(const T& value) {
  std::ostringstream out;
  out.precision(12);
  out << value;
  return out.str();
}

}  // namespace core
}  // namespace inflatable_deployment
