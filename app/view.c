/* anguilla view: one self-contained HTML page of a run (README "anguilla
 * view").  The page is viewer/page.html with three.js (Debian's libjs-three,
 * vendored at build time by viewer/embed.sh), viewer/view.js and the run's
 * data put into it: frames.bin's header and rows (base64), body.csv's
 * sections X, b, c and summary.json.  It needs no network.  Screenshots and
 * videos go through viewer/capture.py: headless Chromium, then ffmpeg. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "view.h"

const char *const VIEW_HELP =
    "usage: anguilla view OUTDIR [-o FILE.html] [--video FILE.mp4] [--fps N]\n"
    "                    [--size WxH] [--screenshot FILE.png] [--at SECONDS]\n"
    "                    [--field F] [--camera C] [--quiet]\n\n"
    "  OUTDIR              a run's files with frames.bin (anguilla run --view, or\n"
    "                      output.frames: F frames per second)\n"
    "  -o, --out FILE.html the page (default OUTDIR/view.html): one file that opens\n"
    "                      from disk with no network; URL fragment #t=SECONDS,\n"
    "                      #field=none|M|M1|M2|M3|n|power, #camera=orbit|follow|top|side\n"
    "  --video FILE.mp4    then render every frame time k/N in headless Chromium and\n"
    "                      encode them with ffmpeg (H.264)\n"
    "  --fps N             the video's frames per second (default 30)\n"
    "  --size WxH          the video's or screenshot's size (default 1280x720)\n"
    "  --screenshot FILE.png  then one PNG of the page at --at SECONDS (default 0)\n"
    "  --field F, --camera C  the colouring and the view of the screenshot and video\n"
    "  -q, --quiet         print nothing on success\n\n"
    "--video and --screenshot need chromium, chromium-driver, python3-selenium and\n"
    "ffmpeg (Debian; scripts/install-deps.sh).  Exit status 0, or 2 (no frames, bad\n"
    "files, a missing program, a failed capture).\n";

/* The contents of path (NUL-terminated, length in *n), or NULL (errno says why). */
static char *read_all(const char *path, size_t *n) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, len = 0;
  char *b = malloc(cap + 1);
  while (b) {
    len += fread(b + len, 1, cap - len, f);
    if (len < cap) break;
    char *nb = realloc(b, 2 * cap + 1);
    if (!nb) { free(b); b = NULL; break; }
    b = nb;
    cap *= 2;
  }
  int bad = ferror(f);
  fclose(f);
  if (!b || bad) { free(b); errno = bad ? EIO : ENOMEM; return NULL; }
  b[len] = 0;
  *n = len;
  return b;
}

/* Write n bytes of b as base64. */
static void put_base64(FILE *f, const unsigned char *b, size_t n) {
  static const char A[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (size_t i = 0; i < n; i += 3) {
    unsigned v = (unsigned)b[i] << 16 | (i + 1 < n ? (unsigned)b[i + 1] << 8 : 0) |
                 (i + 2 < n ? b[i + 2] : 0);
    char q[4] = {A[v >> 18 & 63], A[v >> 12 & 63], i + 1 < n ? A[v >> 6 & 63] : '=',
                 i + 2 < n ? A[v & 63] : '='};
    fwrite(q, 1, 4, f);
  }
}

/* Write JSON text t (n bytes) inside a <script>: "</" becomes "<\/". */
static void put_json(FILE *f, const char *t, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (t[i] == '<' && i + 1 < n && t[i + 1] == '/') fputs("<\\", f);
    else fputc(t[i], f);
  }
}

/* Write s as a JSON string. */
static void put_string(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\') fprintf(f, "\\%c", ch);
    else if (ch < 32 || ch == '<' || ch == '>' || ch == '&') fprintf(f, "\\u%04x", ch);
    else fputc(ch, f);
  }
  fputc('"', f);
}

/* The frames.bin of a run: its header line, the bytes of its whole rows. */
typedef struct {
  char *buf;
  const char *header;     /* NUL-terminated, in buf */
  const unsigned char *rows;
  size_t nbytes;          /* whole rows only: an interrupted run's last one may be cut */
  int ncol, discrete;
} frames_file;

/* Read dir/frames.bin into fr; 0, or -1 with one line in err. */
static int read_frames(const char *dir, frames_file *fr, char *err, size_t errlen) {
  char path[4200];
  snprintf(path, sizeof path, "%s/frames.bin", dir);
  size_t n = 0;
  memset(fr, 0, sizeof *fr);
  if (!(fr->buf = read_all(path, &n))) {
    if (errno == ENOENT)
      snprintf(err, errlen, "%s: no frames: run with `anguilla run --view` or set "
               "output.frames (README \"frames.bin\")", path);
    else snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
    return -1;
  }
  char *nl = memchr(fr->buf, '\n', n), *cols = strstr(fr->buf, "\"columns\": [");
  if (!nl || strncmp(fr->buf, "{\"format\": \"anguilla-frames\"", 28) || !cols || cols > nl) {
    snprintf(err, errlen, "%s: not a frames file of anguilla (no header line)", path);
    return -1;
  }
  *nl = 0;
  fr->header = fr->buf;
  fr->discrete = strstr(fr->buf, "\"discrete\": 1") != NULL;
  int quotes = 0;
  for (const char *p = cols + 12; *p && *p != ']'; p++) quotes += *p == '"';
  fr->ncol = quotes / 2;
  size_t row = 4 * (size_t)fr->ncol, data = n - (size_t)(nl + 1 - fr->buf);
  fr->rows = (const unsigned char *)nl + 1;
  fr->nbytes = row ? data / row * row : 0;
  if (fr->ncol < 14 || fr->nbytes == 0) {
    snprintf(err, errlen, "%s: %s", path, fr->ncol < 14 ? "too few columns" : "holds no frame");
    return -1;
  }
  return 0;
}

/* Write body.csv's columns X, b, c of dir as JSON arrays ("body": {...}); -1
 * with one line in err when the file or a column is missing. */
static int put_body(FILE *f, const char *dir, char *err, size_t errlen) {
  char path[4200];
  snprintf(path, sizeof path, "%s/body.csv", dir);
  size_t n;
  char *t = read_all(path, &n);
  if (!t) { snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno)); return -1; }
  static const char *const want[3] = {"X", "b", "c"};
  int at[3] = {-1, -1, -1}, j = 0;
  char *line = strchr(t, '\n');
  if (line) *line++ = 0;
  for (char *h = t; h; j++) { /* the header's names */
    char *comma = strchr(h, ',');
    if (comma) *comma = 0;
    for (int k = 0; k < 3; k++)
      if (!strcmp(h, want[k])) at[k] = j;
    h = comma ? comma + 1 : NULL;
  }
  if (at[0] < 0 || at[1] < 0 || at[2] < 0) {
    snprintf(err, errlen, "%s: no columns X, b, c", path);
    free(t);
    return -1;
  }
  fputs("\"body\": {", f);
  for (int k = 0; k < 3; k++) {
    fprintf(f, "%s\"%s\": [", k ? ", " : "", want[k]);
    int first = 1;
    for (const char *p = line; p && *p;) { /* each row: its field at[k] */
      const char *q = p;
      for (int i = 0; i < at[k] && q; i++) {
        q = strpbrk(q, ",\n");
        q = q && *q == ',' ? q + 1 : NULL;
      }
      if (q) fprintf(f, first ? "%.9g" : ",%.9g", strtod(q, NULL));
      first = 0;
      p = strchr(p, '\n');
      p = p ? p + 1 : NULL;
    }
    fputc(']', f);
  }
  fputs("}", f);
  free(t);
  return 0;
}

/* Write template bytes from *p up to marker (or the end), *p past it. */
static void put_until(FILE *f, const char **p, const char *marker) {
  const char *m = strstr(*p, marker);
  size_t n = m ? (size_t)(m - *p) : strlen(*p);
  fwrite(*p, 1, n, f);
  *p += n + (m ? strlen(marker) : 0);
}

/* Write the page of dir into f: 0, or -1 with one line in err. */
static int write_page(FILE *f, const char *dir, char *err, size_t errlen) {
  frames_file fr;
  if (read_frames(dir, &fr, err, errlen)) { free(fr.buf); return -1; }
  char *page = malloc(view_page_html_len + 1);
  if (!page) { free(fr.buf); snprintf(err, errlen, "out of memory"); return -1; }
  memcpy(page, view_page_html, view_page_html_len);
  page[view_page_html_len] = 0;
  const char *p = page;
  put_until(f, &p, "<!--DATA-->");
  const char *name = strrchr(dir, '/');
  char base[4200];
  snprintf(base, sizeof base, "%s", dir);
  for (size_t n = strlen(base); n > 1 && base[n - 1] == '/'; n--) base[n - 1] = 0;
  name = strrchr(base, '/');
  fputs("<script>\nwindow.ANGUILLA_DATA = {\"name\": ", f);
  put_string(f, name && name[1] ? name + 1 : base);
  fputs(",\n\"header\": ", f);
  put_json(f, fr.header, strlen(fr.header));
  fputs(",\n", f);
  int rc = 0;
  if (fr.discrete) fputs("\"body\": null", f);
  else rc = put_body(f, dir, err, errlen);
  char path[4200];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  size_t ns = 0;
  char *sum = rc ? NULL : read_all(path, &ns);
  const char *s0 = sum;
  while (s0 && (*s0 == ' ' || *s0 == '\n')) s0++;
  fputs(",\n\"summary\": ", f);
  if (s0 && *s0 == '{') put_json(f, s0, ns - (size_t)(s0 - sum));
  else fputs("null", f);
  free(sum);
  fputs(",\n\"frames\": \"", f);
  put_base64(f, fr.rows, fr.nbytes);
  fputs("\"};\n</script>", f);
  put_until(f, &p, "<!--THREE-->");
  fputs("<script>\n", f);
  fwrite(view_three_js, 1, view_three_js_len, f);
  fputs("\n</script>\n<script>\n", f);
  fwrite(view_orbit_js, 1, view_orbit_js_len, f);
  fputs("\n</script>", f);
  put_until(f, &p, "<!--APP-->");
  fputs("<script>\n", f);
  fwrite(view_app_js, 1, view_app_js_len, f);
  fputs("</script>", f);
  put_until(f, &p, "\1"); /* the rest */
  free(page);
  free(fr.buf);
  return rc;
}

/* Write the page of outdir to html (default outdir/view.html), through a
 * temporary file renamed into place. */
int view_make_page(const char *outdir, const char *html, int quiet) {
  char def[4200], tmp[4300], err[4400];
  if (!view_three_js_len || !view_orbit_js_len) {
    fprintf(stderr, "anguilla view: built without three.js: install libjs-three "
                    "(scripts/install-deps.sh), then make again\n");
    return 2;
  }
  if (!html) {
    snprintf(def, sizeof def, "%s/view.html", outdir);
    html = def;
  }
  const char *slash = strrchr(html, '/');
  snprintf(tmp, sizeof tmp, "%.*s.%s.tmp", slash ? (int)(slash - html + 1) : 0, html,
           slash ? slash + 1 : html);
  FILE *f = fopen(tmp, "w");
  if (!f) {
    fprintf(stderr, "anguilla view: %s: cannot write: %s\n", html, strerror(errno));
    return 2;
  }
  errno = 0;
  int rc = write_page(f, outdir, err, sizeof err);
  int bad = ferror(f);
  bad = fclose(f) || bad;
  if (!rc && bad) snprintf(err, sizeof err, "%s: cannot write: %s", html,
                           errno ? strerror(errno) : "write error");
  if (rc || bad || rename(tmp, html)) {
    if (!rc && !bad) snprintf(err, sizeof err, "%s: cannot rename into place: %s", html,
                              strerror(errno));
    unlink(tmp);
    fprintf(stderr, "anguilla view: %s\n", err);
    return 2;
  }
  if (!quiet) printf("anguilla view: %s\n", html);
  return 0;
}

/* Whether program name is an executable on PATH (or a path that is). */
static int on_path(const char *name) {
  if (strchr(name, '/')) return access(name, X_OK) == 0;
  const char *path = getenv("PATH");
  char buf[4200];
  for (const char *p = path ? path : "/usr/bin:/bin"; *p;) {
    size_t n = strcspn(p, ":");
    snprintf(buf, sizeof buf, "%.*s/%s", (int)n, p, name);
    if (n && access(buf, X_OK) == 0) return 1;
    p += n + (p[n] == ':');
  }
  return 0;
}

/* Run viewer/capture.py on page html with the arguments args (NULL-ended):
 * 0, or 2 with one line on stderr. */
static int capture(const char *html, const char *const *args) {
  const char *py = getenv("ANGUILLA_PYTHON");
  if (!py || !*py) py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  if (!on_path("ffmpeg") || !(on_path("chromium") || on_path("chromium-browser"))) {
    fprintf(stderr, "anguilla view: --video and --screenshot need chromium, chromium-driver, "
                    "python3-selenium and ffmpeg (scripts/install-deps.sh)\n");
    return 2;
  }
  const char *td = getenv("TMPDIR");
  char script[4200];
  snprintf(script, sizeof script, "%s/anguilla-capture-XXXXXX.py", td && *td ? td : "/tmp");
  int fd = mkstemps(script, 3);
  if (fd < 0 || write(fd, view_capture_py, view_capture_py_len) != (ssize_t)view_capture_py_len) {
    fprintf(stderr, "anguilla view: %s: cannot write: %s\n", script, strerror(errno));
    if (fd >= 0) { close(fd); unlink(script); }
    return 2;
  }
  close(fd);
  const char *argv[16] = {py, script, html};
  int n = 3;
  for (int i = 0; args[i] && n < 15; i++) argv[n++] = args[i];
  argv[n] = NULL;
  fflush(NULL);
  pid_t pid = fork();
  if (pid == 0) {
    execvp(py, (char *const *)argv);
    fprintf(stderr, "anguilla view: %s: %s\n", py, strerror(errno));
    _exit(127);
  }
  int st = 0;
  if (pid < 0 || waitpid(pid, &st, 0) < 0) st = -1;
  unlink(script);
  if (st != 0) {
    fprintf(stderr, "anguilla view: the capture in headless Chromium failed\n");
    return 2;
  }
  return 0;
}

/* Whether text is a size WxH of even numbers from 16 to 7680. */
static int good_size(const char *text) {
  int w = 0, h = 0;
  char c;
  return sscanf(text, "%dx%d%c", &w, &h, &c) == 2 && w >= 16 && h >= 16 && w <= 7680 &&
         h <= 7680 && w % 2 == 0 && h % 2 == 0;
}

/* Whether text is a number in (0, hi]. */
static int good_number(const char *text, double hi) {
  char *end;
  double x = strtod(text, &end);
  return end != text && !*end && x > 0 && x <= hi;
}

/* `anguilla view`. */
int view_command(int argc, char **argv) {
  const char *outdir = NULL, *html = NULL, *video = NULL, *shot = NULL, *fps = "30";
  const char *size = "1280x720", *at = NULL, *field = NULL, *cam = NULL;
  int quiet = 0;
  for (int i = 0; i < argc; i++) {
    const char *a = argv[i], **val = NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(VIEW_HELP, stdout); return 0; }
    if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) { quiet = 1; continue; }
    if (!strcmp(a, "-o") || !strcmp(a, "--out")) val = &html;
    else if (!strcmp(a, "--video")) val = &video;
    else if (!strcmp(a, "--fps")) val = &fps;
    else if (!strcmp(a, "--size")) val = &size;
    else if (!strcmp(a, "--screenshot")) val = &shot;
    else if (!strcmp(a, "--at")) val = &at;
    else if (!strcmp(a, "--field")) val = &field;
    else if (!strcmp(a, "--camera")) val = &cam;
    else if (a[0] == '-' && a[1]) {
      fprintf(stderr, "anguilla view: unknown option '%s' (anguilla view --help)\n", a);
      return 2;
    } else if (!outdir) {
      outdir = a;
      continue;
    } else {
      fprintf(stderr, "anguilla view: one run directory only, got '%s' too (anguilla view --help)\n", a);
      return 2;
    }
    if (++i >= argc) {
      fprintf(stderr, "anguilla view: %s needs a value (anguilla view --help)\n", a);
      return 2;
    }
    *val = argv[i];
  }
  if (!outdir) {
    fprintf(stderr, "anguilla view: no run directory (anguilla view --help)\n");
    return 2;
  }
  const char *bad = !good_size(size) ? "--size: WxH with even W and H from 16 to 7680"
                    : !good_number(fps, 240) ? "--fps: a number above 0, at most 240"
                    : at && !(good_number(at, 1e12) || !strcmp(at, "0"))
                        ? "--at: a time >= 0 in seconds" : NULL;
  if (bad) {
    fprintf(stderr, "anguilla view: %s, got '%s'\n", bad,
            bad[2] == 's' ? size : bad[2] == 'f' ? fps : at);
    return 2;
  }
  char def[4200];
  if (!html) {
    snprintf(def, sizeof def, "%s/view.html", outdir);
    html = def;
  }
  int rc = view_make_page(outdir, html, quiet);
  char frag[256];
  snprintf(frag, sizeof frag, "%s%s%s%s", field ? "field=" : "", field ? field : "",
           cam ? (field ? "&camera=" : "camera=") : "", cam ? cam : "");
  if (!rc && shot) {
    char f2[300];
    snprintf(f2, sizeof f2, "t=%s%s%s", at ? at : "0", *frag ? "&" : "", frag);
    const char *args[] = {"--png", shot, "--size", size, "--fragment", f2, NULL};
    rc = capture(html, args);
    if (!rc && !quiet) printf("anguilla view: %s\n", shot);
  }
  if (!rc && video) {
    const char *args[] = {"--mp4", video, "--fps", fps, "--size", size, "--fragment", frag, NULL};
    rc = capture(html, args);
  }
  return rc;
}
