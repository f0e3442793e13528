/* Sets the firmware INDI's parameters by name, for record_indi.py: numbers
 * in, nothing of the firmware's code out. Compiled into the firmware's
 * Python bindings in place of controller_indi.c and
 * position_controller_indi.c, which it includes, so that it can read their
 * own parameter tables (`ctrlINDI`, `posCtrlIndi`; static in UNIT_TEST_MODE)
 * and write through the addresses they list. K_thr is no parameter, but a
 * global of position_controller_indi.c, and is set here by name as well. */
#include <string.h>
#include "controller_indi.c"
#include "position_controller_indi.c"

static int set_in(const struct param_s *table, const char *name, float value) {
  for (int i = 1; !(table[i].type & PARAM_GROUP); i++) {
    if (strcmp(table[i].name, name) != 0) continue;
    if (table[i].type == PARAM_FLOAT) *(float *)table[i].address = value;
    else if (table[i].type == PARAM_UINT8) *(uint8_t *)table[i].address = (uint8_t)value;
    else return 0;
    return 1;
  }
  return 0;
}

/* 1 where `name` is a parameter of ctrlINDI or posCtrlIndi (or K_thr). */
int indiSetParam(const char *name, float value) {
  if (strcmp(name, "K_thr") == 0) { K_thr = value; return 1; }
  return set_in(__params_ctrlINDI, name, value) || set_in(__params_posCtrlIndi, name, value);
}
