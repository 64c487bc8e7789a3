/* SIGINT and SIGTERM caught once into app_stop (app/signals.h). */
#include <string.h>

#include "signals.h"

volatile sig_atomic_t app_stop = 0;

/* Signal handler: records which signal came, nothing else. */
static void on_stop_signal(int sig) { app_stop = sig; }

/* Catch SIGINT and SIGTERM once: what runs ends after its current step (or
 * run) with its files complete; a second one has the default action. */
void app_catch_stop_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
}
