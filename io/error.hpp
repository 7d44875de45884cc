// The error of the ground floor: a file that is missing, unreadable, too large or malformed,
// or a write that failed. The message names the file and the problem. data::DataError is this
// type, so a reader above catches one kind of input error whatever room threw it.
#pragma once

#include <stdexcept>

namespace gesturecl::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gesturecl::io
