// Boundary errors: what failed and why, as one human-readable line.
//
// Failures at a boundary (camera, file, config, model) return Result<T>; per-frame outcomes
// (face lost, not converged) are data, never errors; broken contracts assert.
#pragma once

#include <expected>
#include <string>
#include <utility>

namespace mimic::core {

struct Error {
  std::string message;  // names the thing and what is wrong, e.g. "/dev/video9: no such device"
};

template <class T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> fail(std::string message) {
  return std::unexpected<Error>(Error{std::move(message)});
}

}  // namespace mimic::core
