#pragma once
// Errors that reach the user. Every error names what went wrong in one sentence
// (file, object, field where there is one); the command line prints it and exits
// with the error's status. Nothing below the command line prints or exits itself.
#include <stdexcept>
#include <string>

namespace stokes {

// Exit statuses of the `stokes` command.
enum ExitStatus : int {
  kExitOk = 0,
  kExitInputError = 1,   // a scene, spectrum or data file is missing or wrong, or an output
                         // (standard output included) cannot be written
  kExitUsageError = 2,   // bad command line
  kExitDeviceError = 2,  // no OpenCL platform/device, or the device failed
};

class Error : public std::runtime_error {
 public:
  Error(const std::string& message, int exit_status)
      : std::runtime_error(message), exit_status_(exit_status) {}
  int exit_status() const { return exit_status_; }

 private:
  int exit_status_;
};

// Bad input data: scene files, spectra, tables.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(message, kExitInputError) {}
};

// Bad command-line usage.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message, kExitUsageError) {}
};

// OpenCL platform, device, build or memory trouble.
class DeviceError : public Error {
 public:
  explicit DeviceError(const std::string& message) : Error(message, kExitDeviceError) {}
};

}  // namespace stokes
