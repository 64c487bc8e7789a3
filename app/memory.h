/* The command line's memory (app/memory.c). */
#ifndef ANGUILLA_APP_MEMORY_H
#define ANGUILLA_APP_MEMORY_H

#include <stddef.h>

/* The next `bytes` of malloc's heap on 2 MB pages, faulted in now (anguilla
 * run); before malloc's first block (it starts the heap on a 2 MB boundary). */
void app_heap_reserve(size_t bytes);

#endif
