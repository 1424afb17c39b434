#pragma once
// Command-line parsing for the `stokes` subcommands: options of the form --name VALUE
// (or --name=VALUE) and positional arguments. Errors are UsageError (exit status 2).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace stokes::cli {

class Args {
 public:
  // `value_options`: options that take a value; `flags`: options that don't.
  // `repeatable`: value options that may be given more than once.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& value_options,
       const std::set<std::string>& flags, const std::set<std::string>& repeatable = {});

  const std::vector<std::string>& positional() const { return positional_; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::optional<std::string> value(const std::string& name) const;
  std::vector<std::string> values(const std::string& name) const;

  std::string string_or(const std::string& name, const std::string& fallback) const;
  // Integer option; UsageError unless it parses completely and lies in [lo, hi].
  long integer_or(const std::string& name, long fallback, long lo, long hi) const;
  double number_or(const std::string& name, double fallback) const;

 private:
  std::vector<std::string> positional_;
  std::set<std::string> flags_;
  std::map<std::string, std::vector<std::string>> values_;
};

// --res WIDTHxHEIGHT, each in [1, 32768] (stokes render, stokes info); UsageError otherwise.
void parse_resolution(const std::string& s, int* w, int* h);

}  // namespace stokes::cli
