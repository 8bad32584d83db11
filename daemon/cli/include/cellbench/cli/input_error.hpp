#pragma once

#include <stdexcept>

namespace cellbench::cli {

/// A malformed input file other than a CSV syntax error (those are CsvError): the message names
/// the file and the line (CSV) or the key (JSON).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cellbench::cli
