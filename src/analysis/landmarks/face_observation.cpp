// Compiles the header alone: it must be self-contained.
#include "analysis/landmarks/face_observation.h"
