#include "core/thread_count.h"

#include <omp.h>

namespace umbra {

int ResolveThreadCount(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

}  // namespace umbra
