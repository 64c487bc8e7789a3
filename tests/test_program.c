/* The program's file: its code and read-only data on 2 MB boundaries, each
 * a whole number of 2 MB (app/static/hugetext.ld, when the build says
 * ANGUILLA_HUGETEXT=yes), and the pagecache tool that reads such a file into
 * the page cache in 2 MB pages (app/tools/pagecache.c, $ANGUILLA_PAGECACHE,
 * default build/pagecache): the bytes stay as they were, and a file that
 * cannot be read gets one line and exit 2.  The binary is $ANGUILLA (default
 * build/anguilla), run from the repository root. */
#define _XOPEN_SOURCE 700 /* nftw, mkdtemp */

#define SCRATCH_PREFIX "/tmp/anguilla_program_XXXXXX"
#include "clitest.h"

#include <elf.h>

#define HUGE_PAGE 0x200000UL

/* The pagecache tool under test. */
static const char *pagecache(void) {
  const char *p = getenv("ANGUILLA_PAGECACHE");
  return p && *p ? p : "build/pagecache";
}

/* The tool run with the NULL-terminated arguments, captured. */
static result run_pagecache(const fx *f, ...) {
  args a;
  a.n = 0;
  a.v[a.n++] = pagecache();
  va_list ap;
  va_start(ap, f);
  for (const char *s; (s = va_arg(ap, const char *));) {
    assert_true(a.n < MAX_ARGS);
    a.v[a.n++] = s;
  }
  va_end(ap);
  a.v[a.n] = NULL;
  return run_args(f, &a);
}

/* The program's loaded segments: the code's and the read-only data's start
 * on 2 MB boundaries in memory and in the file, at the same place within
 * 2 MB, and end on one, all from the file (no zero fill): a start can map
 * each 2 MB with one entry. */
static void test_segments_on_2mb(void **state) {
  (void)state;
  const char *h = getenv("ANGUILLA_HUGETEXT");
  if (!h || strcmp(h, "yes")) skip(); /* a build without the layout (APP_HUGETEXT=) */
  size_t len;
  char *img = slurp(binary(), &len);
  assert_true(len > sizeof(Elf64_Ehdr));
  const Elf64_Ehdr *eh = (const Elf64_Ehdr *)img;
  assert_memory_equal(eh->e_ident, ELFMAG, SELFMAG);
  assert_int_equal(eh->e_ident[EI_CLASS], ELFCLASS64);
  assert_true(eh->e_phoff + (size_t)eh->e_phnum * sizeof(Elf64_Phdr) <= len);
  const Elf64_Phdr *ph = (const Elf64_Phdr *)(img + eh->e_phoff);
  int code = 0, rodata = 0;
  for (int i = 0; i < eh->e_phnum; i++) {
    const Elf64_Phdr *p = &ph[i];
    if (p->p_type != PT_LOAD || (p->p_flags & PF_W)) continue;
    if (p->p_offset == 0 && p->p_memsz < HUGE_PAGE) continue; /* the ELF headers' page */
    if (p->p_flags & PF_X) code++;
    else rodata++;
    if (p->p_vaddr % HUGE_PAGE || p->p_offset % HUGE_PAGE || p->p_memsz % HUGE_PAGE ||
        p->p_filesz != p->p_memsz)
      fail_msg("segment %d (flags %x): at %#lx, file offset %#lx, %#lx bytes (%#lx in the "
               "file): not whole 2 MB pages", i, (unsigned)p->p_flags, (unsigned long)p->p_vaddr,
               (unsigned long)p->p_offset, (unsigned long)p->p_memsz,
               (unsigned long)p->p_filesz);
  }
  assert_int_equal(code, 1);
  assert_int_equal(rodata, 1);
  free(img);
}

/* A file of n bytes of a pattern that differs in every 4 kB page. */
static void pattern_file(const char *path, size_t n) {
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  for (size_t i = 0; i < n; i++) fputc((int)((i * 2654435761u) >> 13 & 0xff), fp);
  assert_int_equal(fclose(fp), 0);
}

/* The file at path is still the pattern of n bytes. */
static void assert_pattern(const char *path, size_t n) {
  size_t len;
  unsigned char *s = (unsigned char *)slurp(path, &len);
  assert_int_equal(len, n);
  for (size_t i = 0; i < n; i++)
    if (s[i] != (unsigned char)((i * 2654435761u) >> 13 & 0xff))
      fail_msg("%s: byte %zu changed", path, i);
  free(s);
}

/* pagecache, with 2 MB pages and without (-s), reads the file again and
 * leaves its bytes as they were; -v says how much of it its mapping got on
 * 2 MB pages, out of the file's size in kB. */
static void test_pagecache_keeps_bytes(void **state) {
  fx *f = *state;
  char path[PATH_LEN], want[PATH_LEN + 64];
  const size_t n = 5 * HUGE_PAGE / 2 + 123; /* two whole 2 MB pages and a partial one */
  pattern_file(in_dir(f, "data.bin", path), n);
  const char *modes[][2] = {{"-v", NULL}, {"-v", "-s"}, {"-s", NULL}};
  for (int m = 0; m < 3; m++) {
    result r = modes[m][1] ? run_pagecache(f, modes[m][0], modes[m][1], path, NULL)
                           : run_pagecache(f, modes[m][0], path, NULL);
    if (r.status != 0) fail_msg("%s %s: exit %d, stderr: %s", modes[m][0],
                                modes[m][1] ? modes[m][1] : "", r.status, r.err);
    assert_string_equal(r.err, "");
    if (!strcmp(modes[m][0], "-v")) {
      long kb = -2, total = -1;
      snprintf(want, sizeof want, "pagecache: %s: %%ld of %%ld kB on 2 MB pages\n", path);
      assert_int_equal(sscanf(r.out, want, &kb, &total), 2);
      assert_int_equal(total, (long)((n + 4095) / 4096 * 4));
      assert_true(kb >= -1 && kb <= 4096); /* -1: the kernel does not say */
      if (modes[m][1]) assert_true(kb <= 0); /* -s: no 2 MB pages */
    } else {
      assert_string_equal(r.out, "");
    }
    result_free(&r);
    assert_pattern(path, n);
  }
}

/* A file that cannot be read: one line naming it, exit 2, the other files
 * still done; no file or an unknown option: the usage line, exit 2. */
static void test_pagecache_errors(void **state) {
  fx *f = *state;
  char path[PATH_LEN], missing[PATH_LEN];
  pattern_file(in_dir(f, "ok.bin", path), 8192);
  in_dir(f, "missing.bin", missing);
  result r = run_pagecache(f, missing, path, NULL);
  assert_int_equal(r.status, 2);
  char want[PATH_LEN + 64];
  snprintf(want, sizeof want, "pagecache: %s: No such file or directory\n", missing);
  assert_string_equal(r.err, want);
  result_free(&r);
  assert_pattern(path, 8192);
  r = run_pagecache(f, NULL);
  assert_int_equal(r.status, 2);
  assert_string_equal(r.err, "usage: pagecache [-v] [-s] FILE...\n");
  result_free(&r);
  r = run_pagecache(f, "-x", path, NULL);
  assert_int_equal(r.status, 2);
  assert_string_equal(r.err, "usage: pagecache [-v] [-s] FILE...\n");
  result_free(&r);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_segments_on_2mb),
      cmocka_unit_test_setup_teardown(test_pagecache_keeps_bytes, setup, teardown),
      cmocka_unit_test_setup_teardown(test_pagecache_errors, setup, teardown),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
