// Error types shared by every bedwave library. The command line maps them to exit codes:
// InputError -> 2 (bad scene, bad option), RunError -> 1 (a run that failed or stopped early).
#pragma once

#include <stdexcept>
#include <string>

namespace bedwave {

// Bad input: names the key, the value and what is allowed, so one line tells the user the fix.
class InputError : public std::runtime_error {
  public:
    InputError(std::string key, std::string value, std::string allowed)
        : std::runtime_error(format(key, value, allowed)),
          key_(std::move(key)),
          value_(std::move(value)),
          allowed_(std::move(allowed)) {}
    // Free-form message (e.g. a TOML syntax error with its line number).
    explicit InputError(const std::string& message) : std::runtime_error(message) {}

    const std::string& key() const { return key_; }
    const std::string& value() const { return value_; }
    const std::string& allowed() const { return allowed_; }

  private:
    static std::string format(const std::string& k, const std::string& v, const std::string& a) {
        return "invalid value for '" + k + "': " + v + " (allowed: " + a + ")";
    }
    std::string key_, value_, allowed_;
};

// A run that failed (blow-up, solver failure, interrupted): the message says where and why.
class RunError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

}  // namespace bedwave
