/* anguilla: the poly-articulated prototype; kept for programs that include
 * it by this name (the declarations live in anguilla/chain.h). */
#ifndef ANGUILLA_CHAIN_COMPAT_H
#define ANGUILLA_CHAIN_COMPAT_H
#include "anguilla.h"
#include "anguilla/chain.h"
#endif
