/* The one cold-path scratch object (ownership rule: sins/scratch.h). */
#include "sins/scratch.h"

sins_scratch_t sins_scratch;
