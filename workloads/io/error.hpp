#pragma once
// One error type for the whole toolkit. It carries its context (file, offset or field, what
// was expected) in the message; cli/ catches it once and prints one line.
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace spikenerf {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> f, Args&&... args) {
  throw Error(fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace spikenerf
