// Compiles the header alone: it must be self-contained.
#include "capture/frame_source.h"
