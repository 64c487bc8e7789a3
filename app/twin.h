/* The program linked statically, and its twin linked with the shared
 * libraries for what loads one (app/twin.c). */
#ifndef APP_TWIN_H
#define APP_TWIN_H

/* 1 when this program has no dynamic loader (linked with -static). */
int app_linked_statically(void);

/* Replace this process by the twin anguilla-dynamic (beside this program,
 * or in ../libexec/anguilla), same arguments; returns only when it cannot,
 * with the reason printed for command cmd: 2. */
int app_exec_twin(const char *cmd, char **argv);

#endif
