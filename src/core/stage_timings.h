// Per-stage timings carried along with a datum through the pipeline.
//
// A fixed-capacity list of (stage name, microseconds): no allocation per frame. Stage names
// are string literals with static storage. Not thread-safe; each datum is owned by one stage
// at a time.
#pragma once

#include <array>
#include <cassert>
#include <cstdint>
#include <string_view>

namespace mimic::core {

class StageTimings {
 public:
  static constexpr int kCapacity = 8;

  // Records (or overwrites) the time spent in `stage`. Requires: stage has static storage.
  void set(const char* stage, int64_t micros) {
    for (int i = 0; i < count_; ++i) {
      if (std::string_view(entries_[i].stage) == stage) {
        entries_[i].micros = micros;
        return;
      }
    }
    assert(count_ < kCapacity && "StageTimings: too many stages");
    if (count_ < kCapacity) entries_[count_++] = {stage, micros};
  }

  // Returns the time recorded for `stage`, or -1 when none was.
  int64_t get(std::string_view stage) const {
    for (int i = 0; i < count_; ++i)
      if (entries_[i].stage == stage) return entries_[i].micros;
    return -1;
  }

  struct Entry {
    const char* stage = "";
    int64_t micros = 0;
  };
  const Entry* begin() const { return entries_.data(); }
  const Entry* end() const { return entries_.data() + count_; }
  int size() const { return count_; }

 private:
  std::array<Entry, kCapacity> entries_{};
  int count_ = 0;
};

}  // namespace mimic::core
