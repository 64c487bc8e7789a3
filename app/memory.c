/* The command line's memory: the start of malloc's heap on 2 MB pages,
 * faulted in with one call (docs/performance.md "Processors, pages and
 * run.h5"). */
#define _GNU_SOURCE
#include "memory.h"

#include <malloc.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23 /* Linux 5.14; older kernels refuse it: faults as before */
#endif
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25 /* Linux 6.1; refused before: that 2 MB stays on 4 kB pages */
#endif
#define HUGE_PAGE ((uintptr_t)2 << 20)

/* Where malloc's first growth lands (kept, so that it is not optimised away). */
static void *volatile first_block;

/* Start malloc's heap on a 2 MB boundary, grow it by `bytes`, ask for
 * transparent huge pages over them and fault them in at once.  A 4 kB page
 * faulted on first touch costs 5 to 10 us on a virtual machine; a run's 500
 * of them cost more than its writing of run.h5.  malloc's growth wrote its
 * block headers on 4 kB pages before the advice: those are collapsed into a
 * huge page (else the first 2 MB would stay on 4 kB pages, each first write
 * 4 us).  Advice only: where the kernel refuses any of it, the heap is
 * malloc's usual one. */
void app_heap_reserve(size_t bytes) {
#if defined(M_TOP_PAD) && defined(M_MMAP_THRESHOLD) && defined(MADV_HUGEPAGE)
  mallopt(M_MMAP_THRESHOLD, 1 << 20); /* HDF5's 512 kB caches on the heap too */
  mallopt(M_TRIM_THRESHOLD, 64 << 20); /* freed memory stays in the process */
#ifdef M_ARENA_MAX
  mallopt(M_ARENA_MAX, 1); /* the second thread's blocks from this heap too, not 4 kB pages of its own */
#endif
  mallopt(M_TOP_PAD, (int)bytes);
  uintptr_t brk0 = (uintptr_t)sbrk(0);
  uintptr_t start = (brk0 + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
  if (brk0 == (uintptr_t)-1 || sbrk((intptr_t)(start - brk0)) == (void *)-1) return;
  first_block = malloc(HUGE_PAGE / 2); /* the heap grows from start by bytes and more */
  free(first_block);
  uintptr_t end = (uintptr_t)sbrk(0) & ~(HUGE_PAGE - 1);
  uintptr_t want = start + ((bytes + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1));
  if (end > want) end = want;
  if (end <= start || madvise((void *)start, end - start, MADV_HUGEPAGE)) return;
  madvise((void *)start, end - start, MADV_COLLAPSE); /* fails where nothing was mapped */
  madvise((void *)start, end - start, MADV_POPULATE_WRITE);
#else
  (void)bytes;
#endif
}
