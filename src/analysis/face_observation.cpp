// Compiles the header alone: it must be self-contained.
#include "analysis/face_observation.h"
