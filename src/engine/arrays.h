/* Allocation lists in MuJoCo's X-macro style.  A list LIST(ARR) names each
 * array of one allocation once, as ARR(owner, field, count): owner->field gets
 * count doubles.  The same list sizes the block, carves it, frees it and
 * checks it.  Under AddressSanitizer every array is allocated on its own
 * instead of carved, so that `make sanitize` checks the bounds of each array,
 * not only those of the block.  Private to the library. */
#ifndef AN_ARRAYS_H
#define AN_ARRAYS_H

#include <stdlib.h>

#if defined(__SANITIZE_ADDRESS__)
#define AN_ARRAYS_EACH 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AN_ARRAYS_EACH 1
#endif
#endif
#ifndef AN_ARRAYS_EACH
#define AN_ARRAYS_EACH 0 /* one block */
#endif

/* The expansions of ARR: count the doubles, carve the block at an_p_, allocate
 * one array, free one array, check that each array starts where the one
 * before it ends (inside the block) or, allocated alone, exists. */
#define AN_ARR_COUNT(o, f, n) an_n_ += (size_t)(n);
#define AN_ARR_CARVE(o, f, n) (o)->f = an_p_; an_p_ += (size_t)(n);
#define AN_ARR_ALLOC(o, f, n) \
  if (!((o)->f = calloc((size_t)(n) > 0 ? (size_t)(n) : 1, sizeof(double)))) an_ok_ = 0;
#define AN_ARR_FREE(o, f, n) free((o)->f);
#define AN_ARR_CHECK(o, f, n) \
  an_ok_ = an_ok_ && (o)->f && (AN_ARRAYS_EACH || (o)->f == an_p_); \
  an_p_ = (o)->f + (size_t)(n);

/* Allocate the arrays of LIST, zeroed (one block whose start is the list's
 * first array); ok = 0 when out of memory (AN_ARRAYS_FREE then frees the rest). */
#define AN_ARRAYS_ALLOC(LIST, ok)                                \
  do {                                                           \
    int an_ok_ = 1;                                              \
    if (AN_ARRAYS_EACH) {                                        \
      LIST(AN_ARR_ALLOC)                                         \
    } else {                                                     \
      size_t an_n_ = 0;                                          \
      LIST(AN_ARR_COUNT)                                         \
      double *an_p_ = calloc(an_n_ > 0 ? an_n_ : 1, sizeof(double)); \
      if (an_p_) {                                               \
        LIST(AN_ARR_CARVE)                                       \
      } else {                                                   \
        an_ok_ = 0;                                              \
      }                                                          \
    }                                                            \
    (ok) = an_ok_;                                               \
  } while (0)

/* Free the arrays of LIST allocated by AN_ARRAYS_ALLOC (first: its first array). */
#define AN_ARRAYS_FREE(LIST, first) \
  do {                              \
    if (AN_ARRAYS_EACH) {           \
      LIST(AN_ARR_FREE)             \
    } else {                        \
      free(first);                  \
    }                               \
  } while (0)

/* ok = 1 when every array of LIST lies in the block, in the list's order,
 * without overlap, from the first array on (alone: when each exists). */
#define AN_ARRAYS_CHECK(LIST, first, ok) \
  do {                                   \
    int an_ok_ = 1;                      \
    const double *an_p_ = (first);       \
    LIST(AN_ARR_CHECK)                   \
    (ok) = an_ok_;                       \
  } while (0)

#endif
