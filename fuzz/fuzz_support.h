// Helpers shared by the libFuzzer targets: a per-process scratch folder for the readers that
// take a path, and input splitting for readers of several files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace mimic::fuzz {

// A folder of this process under $TMPDIR (or /tmp), created on first use, removed at exit.
const std::string& scratchDir();

// Writes bytes to scratchDir()/name (replacing it) and returns the path; aborts on I/O errors
// (they are the fuzzing machine's fault, not the input's).
std::string writeScratchFile(const std::string& name, std::string_view bytes);

// The parts of data separated by `separator` (at most maxParts: the last holds the rest).
std::vector<std::string_view> splitInput(const uint8_t* data, size_t size, std::string_view separator,
                                         size_t maxParts);

}  // namespace mimic::fuzz
