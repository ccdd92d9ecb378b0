// Loopbook bench firmware. Open this folder in the Arduino IDE, pick the board (MKR Zero, Uno or
// Mega 2560) and upload. The rig is described in config.h; the protocol in docs/protocol.md.
//
// Everything the firmware does lives in the portable core in src/core/ (no Arduino include);
// board_hbridge.cpp (Uno, Mega) and board_mkr.cpp (MKR Zero + MKR Motor Carrier) connect it to
// the hardware.
#include "board.h"

void setup() { loopbook_setup(); }

void loop() { loopbook_loop(); }
