// Typed exceptions. Every user error throws one of these with a message that
// says what was wrong and what is allowed; nothing prints and returns.
// Python maps them: InvalidArgument/FormatError -> ValueError,
// TypeMismatch -> TypeError, IoError -> OSError (FileNotFoundError if missing).
#pragma once

#include <stdexcept>
#include <string>

namespace segstereo {

// Base of every exception segstereo throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A value is out of range or inconsistent (sizes differ, empty image, bad option).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// A value has the wrong kind (pixel type, channel count, array rank).
class TypeMismatch : public Error {
 public:
  using Error::Error;
};

// A file could not be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

// A missing file (a subclass so callers can tell it from an unreadable one).
class FileNotFound : public IoError {
 public:
  using IoError::IoError;
};

// A file was read but its contents are malformed (bad header, truncated, bad key).
class FormatError : public Error {
 public:
  using Error::Error;
};

}  // namespace segstereo
