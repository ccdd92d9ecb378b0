// The two entry points each board file defines (exactly one is compiled, by architecture).
#ifndef LOOPBOOK_BOARD_H
#define LOOPBOOK_BOARD_H

void loopbook_setup();
void loopbook_loop();

#endif
