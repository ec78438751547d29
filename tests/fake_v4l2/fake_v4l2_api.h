// The C interface of the fake_v4l2 LD_PRELOAD shim (fake_v4l2.cpp) for the tests that run
// under it: they look the functions up with dlsym(RTLD_DEFAULT, ...) so that the test binary
// does not link the shim (without LD_PRELOAD the lookup fails and the test says so).
#pragma once

#include <stdint.h>

extern "C" {

struct MimicFakeV4l2Stats {
  int64_t opens;           // successful opens of the fake device
  int64_t opensWhileGone;  // opens refused (ENOENT) while the device was away
  int64_t closes;
  int64_t streamons;
  int64_t qbufs, dqbufs;
  int64_t requeues;         // QBUFs of a buffer the caller had dequeued (not the first queueing)
  int64_t heldAtStreamoff;  // buffers dequeued and never queued again when streaming stopped
  int64_t eagains;          // DQBUF calls answered EAGAIN
  int64_t spuriousWakeups;  // wake-ups written without a buffer (MIMIC_FAKE_V4L2_EAGAIN_EVERY)
  int64_t framesFilled;     // buffers filled by the producer
  int64_t framesDropped;    // ticks with no queued buffer
  int64_t errorBuffers;     // buffers flagged V4L2_BUF_FLAG_ERROR
  int64_t disconnects;
  int64_t goneAtUs, backAtUs;   // CLOCK_MONOTONIC of the last disconnection and its end
  int64_t busyReqbufs;          // REQBUFS refused because buffers were still mapped
  int64_t mappingsLeftAtClose;  // buffer views still mapped when their fd was closed
  int64_t signalOverflows;      // wake-up bytes that did not fit in the pipe
  int64_t openDevices;          // fds open now
  int64_t liveMappings;         // buffer views mapped now
};

using MimicFakeV4l2LoadedFn = int (*)(void);
using MimicFakeV4l2ResetFn = void (*)(void);
using MimicFakeV4l2StatsFn = void (*)(MimicFakeV4l2Stats*);

}  // extern "C"
