/* The one cold-path scratch object (ownership rule: sins/scratch.h). */
#include "scratch.h"

sins_scratch_t sins_scratch;
