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
#define HUGE_PAGE ((uintptr_t)2 << 20)

extern char __data_start[], _end[]; /* the program's .data and .bss (the linker's) */

/* Fault in the program's writable data (.data, .bss: 20 pages) at once: a
 * write fault maps one page, without fault-around.  Most are written before
 * main; this saves the 4 faults of the others. */
static void prefault_data(uintptr_t page) {
  const uintptr_t a = (uintptr_t)__data_start & ~(page - 1), b = (uintptr_t)_end;
  if (b > a) madvise((void *)a, b - a, MADV_POPULATE_WRITE);
}

/* Where malloc's first growth lands (kept, so that it is not optimised away). */
static void *volatile first_block;

/* The untouched rest of the heap malloc made before main (the C library's
 * start takes a block: 132 kB grown, a few hundred bytes used), kept. */
static void *volatile first_heap_rest;

/* Take that rest out of malloc's hands, untouched.  Once the heap moves to
 * the 2 MB boundary, malloc keeps it as a free block and served the run's
 * first small blocks from it, on fresh 4 kB pages: 17 page faults (0.16 ms)
 * for the second thread's ring alone, and about 30 in all. */
static void take_first_heap(void) {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 33)
  const size_t top = mallinfo2().keepcost, keep = 4096; /* the top block's size; a page left */
  if (top > 4 * keep) first_heap_rest = malloc(top - keep);
#endif
}

/* Start malloc's heap one page below a 2 MB boundary, grow it by more than
 * `bytes`, ask for transparent huge pages over the `bytes` from the boundary
 * and fault them in at once.  A 4 kB page faulted on first touch costs 5 to
 * 10 us on a virtual machine; a run's 500 of them cost more than its writing
 * of run.h5.  malloc writes a block's header before the block and the free
 * space's after it: the first block starts in the page below the boundary
 * and ends past the huge pages, so that no header lands on them before the
 * advice (a header there kept its 2 MB on 4 kB pages, or needed a
 * MADV_COLLAPSE of 0.4 ms).  Advice only: where the kernel refuses any of
 * it, the heap is malloc's usual one. */
void app_heap_reserve(size_t bytes) {
#if defined(M_TOP_PAD) && defined(M_MMAP_THRESHOLD) && defined(MADV_HUGEPAGE)
  mallopt(M_MMAP_THRESHOLD, 64 << 20); /* the first block on the heap, whatever its size */
  mallopt(M_TRIM_THRESHOLD, 64 << 20); /* freed memory stays in the process */
#ifdef M_ARENA_MAX
  mallopt(M_ARENA_MAX, 1); /* the second thread's blocks from this heap too, not 4 kB pages of its own */
#endif
  mallopt(M_TOP_PAD, 0); /* the heap is the first block: the free space then is the huge pages */
  const uintptr_t page = 4096, len = (bytes + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
  take_first_heap();
  prefault_data(page);
  uintptr_t brk0 = (uintptr_t)sbrk(0);
  uintptr_t start = (brk0 + page + HUGE_PAGE - 1) & ~(HUGE_PAGE - 1);
  if (brk0 != (uintptr_t)-1 && sbrk((intptr_t)(start - page - brk0)) != (void *)-1) {
    first_block = malloc(len + 2 * page); /* from start - page to past start + len */
    if (first_block && (uintptr_t)first_block < start && (uintptr_t)sbrk(0) >= start + len &&
        !madvise((void *)start, len, MADV_HUGEPAGE))
      madvise((void *)start, len, MADV_POPULATE_WRITE);
    free(first_block);
  }
  mallopt(M_MMAP_THRESHOLD, 1 << 20); /* HDF5's 512 kB caches on the heap too, not the phase cache */
  mallopt(M_TOP_PAD, (int)bytes);      /* past them, the heap grows `bytes` at a time */
#else
  (void)bytes;
#endif
}
