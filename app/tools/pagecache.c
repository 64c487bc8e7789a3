/* pagecache FILE...: each file's pages in the page cache dropped and read
 * again through a 2 MB-aligned mapping advised for huge pages, so that the
 * kernel caches each whole 2 MB of it as one 2 MB page (where its file
 * system keeps large folios: ext4 from Linux 6.16, XFS, tmpfs).  A program
 * laid out on 2 MB boundaries (app/static/hugetext.ld) then maps its code
 * with one entry per 2 MB at every start, instead of touching its ~1100
 * 4 kB pages one by one (docs/performance.md "Code on 2 MB pages").
 * Pages another process has mapped stay as they are; nothing is written.
 * -v: how much of each file its own mapping got on 2 MB pages; -s: read
 * again without the advice, as a program's first start leaves its cache (the
 * comparison in make bench).  Exit 0, or 2 with a line on stderr for a file
 * that cannot be read. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#define HUGE ((size_t)2 << 20)

/* kB of the mapping at addr that /proc/self/smaps shows as 2 MB file
 * pages (FilePmdMapped); -1 when unknown. */
static long pmd_kb(const void *addr) {
  FILE *f = fopen("/proc/self/smaps", "r");
  if (!f) return -1;
  char line[512];
  int in = 0;
  long kb = -1;
  while (fgets(line, sizeof line, f)) {
    unsigned long a, b;
    if (sscanf(line, "%lx-%lx ", &a, &b) == 2 && strchr(line, '-') < strchr(line, ' '))
      in = (uintptr_t)addr == a;
    else if (in && sscanf(line, "FilePmdMapped: %ld kB", &kb) == 1)
      break;
  }
  fclose(f);
  return kb;
}

/* File path's page cache read again, in 2 MB pages unless small; 0 or -1. */
static int recache(const char *path, int verbose, int small) {
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  struct stat st;
  if (fd < 0 || fstat(fd, &st)) {
    fprintf(stderr, "pagecache: %s: %s\n", path, strerror(errno));
    if (fd >= 0) close(fd);
    return -1;
  }
  const size_t n = ((size_t)st.st_size + 4095) & ~(size_t)4095;
  if (n == 0) {
    close(fd);
    return 0;
  }
  fdatasync(fd); /* the linker's dirty pages written: only clean pages are dropped */
  posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  char *room = mmap(NULL, n + HUGE, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  char *p = MAP_FAILED;
  if (room != MAP_FAILED) {
    char *at = (char *)(((uintptr_t)room + HUGE - 1) & ~(uintptr_t)(HUGE - 1));
    p = mmap(at, n, PROT_READ, MAP_PRIVATE | MAP_FIXED, fd, 0);
  }
  if (p == MAP_FAILED) {
    fprintf(stderr, "pagecache: %s: %s\n", path, strerror(errno));
    close(fd);
    return -1;
  }
#ifdef MADV_HUGEPAGE
  if (!small) madvise(p, n, MADV_HUGEPAGE); /* advice: refused, the cache is read in small pages */
#endif
  volatile char sink = 0;
  for (size_t i = 0; i < n; i += 4096) sink += p[i];
  (void)sink;
  if (verbose) {
    long kb = pmd_kb(p);
    printf("pagecache: %s: %ld of %zu kB on 2 MB pages\n", path, kb, n >> 10);
  }
  munmap(room, n + HUGE);
  close(fd);
  return 0;
}

/* Entry point: each FILE argument. */
int main(int argc, char **argv) {
  int verbose = 0, small = 0, rc = 0, i = 1;
  for (; i < argc && argv[i][0] == '-' && argv[i][1] && !argv[i][2]; i++) {
    if (argv[i][1] == 'v') verbose = 1;
    else if (argv[i][1] == 's') small = 1;
    else break;
  }
  if (i >= argc || argv[i][0] == '-') {
    fprintf(stderr, "usage: pagecache [-v] [-s] FILE...\n");
    return 2;
  }
  for (; i < argc; i++)
    if (recache(argv[i], verbose, small)) rc = 2;
  return rc;
}
