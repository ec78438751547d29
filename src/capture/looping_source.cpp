#include "capture/looping_source.h"

#include <cassert>
#include <cmath>
#include <spdlog/spdlog.h>

namespace mimic::capture {

core::Result<std::unique_ptr<LoopingSource>> LoopingSource::open(Factory factory, int passes) {
  assert(passes >= 1 && factory);
  auto first = factory();
  if (!first) return std::unexpected(first.error());
  return std::unique_ptr<LoopingSource>(
      new LoopingSource(std::move(factory), passes, std::move(*first)));
}

LoopingSource::LoopingSource(Factory factory, int passes, std::unique_ptr<FrameSource> first)
    : factory_(std::move(factory)),
      passes_(passes),
      name_(first->describe()),
      fps_(first->nominalFps()),
      current_(std::move(first)) {}

core::Result<std::optional<Frame>> LoopingSource::next() {
  for (;;) {
    if (interrupted_.load()) return std::nullopt;
    FrameSource* source = nullptr;
    {
      std::lock_guard lock(mutex_);
      source = current_.get();
    }
    if (!source) return std::nullopt;
    auto frame = source->next();  // only this thread replaces current_, so source stays valid
    if (!frame) {
      return std::unexpected(core::Error{frame.error().message +
                                         (passes_ > 1 ? " (pass " + std::to_string(pass_ + 1) +
                                                            " of " + std::to_string(passes_) + ")"
                                                      : std::string())});
    }
    if (frame->has_value()) {
      Frame& f = **frame;
      if (rebase_) {  // the first frame of a new pass lands one period after the last one
        const double periodUs = fps_ > 0 ? 1e6 / fps_ : 40000.0;
        tsBaseUs_ = lastTsUs_ + std::llround(periodUs) - f.timestampUs;
        rebase_ = false;
      }
      f.seq += seqBase_;
      f.timestampUs += tsBaseUs_;
      lastSeq_ = f.seq;
      lastTsUs_ = f.timestampUs;
      return frame;
    }
    // The pass ended.
    if (interrupted_.load() || pass_ + 1 >= passes_) return std::nullopt;
    if (lastSeq_ < seqBase_) {  // an empty pass: looping it would spin forever
      return std::unexpected(core::Error{name_ + ": no frames in pass " +
                                         std::to_string(pass_ + 1) + ", cannot loop"});
    }
    if (firstPassFrames_.load() < 0) firstPassFrames_.store(lastSeq_ + 1);
    auto reopened = factory_();
    if (!reopened) {
      return std::unexpected(core::Error{reopened.error().message + " (re-opening for pass " +
                                         std::to_string(pass_ + 2) + " of " +
                                         std::to_string(passes_) + ")"});
    }
    seqBase_ = lastSeq_ + 1;
    rebase_ = true;
    ++pass_;
    spdlog::debug("{}: pass {} of {}", name_, pass_ + 1, passes_);
    std::lock_guard lock(mutex_);
    current_ = std::move(*reopened);
    if (interrupted_.load()) current_->interrupt();
  }
}

void LoopingSource::interrupt() {
  interrupted_.store(true);
  std::lock_guard lock(mutex_);
  if (current_) current_->interrupt();
}

std::string LoopingSource::describe() const {
  return passes_ > 1 ? name_ + " (x" + std::to_string(passes_) + ")" : name_;
}

int64_t LoopingSource::expectedFrameCount() const {
  // Known from the file's header before the first pass ends; exact after it.
  int64_t perPass = firstPassFrames_.load();
  if (perPass < 0) {
    std::lock_guard lock(mutex_);
    perPass = current_ ? current_->expectedFrameCount() : -1;
  }
  return perPass < 0 ? -1 : perPass * passes_;
}

}  // namespace mimic::capture
