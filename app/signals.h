/* The stop signals of the commands (run, sweep, optimize): SIGINT and SIGTERM
 * caught once into app_stop, which the library's loops poll between steps or
 * runs; a second signal has the default action (app/signals.c). */
#ifndef AN_APP_SIGNALS_H
#define AN_APP_SIGNALS_H

#include <signal.h>

/* The signal that asked the command to stop, 0 while none came. */
extern volatile sig_atomic_t app_stop;
/* Catch SIGINT and SIGTERM once into app_stop. */
void app_catch_stop_signals(void);

#endif
