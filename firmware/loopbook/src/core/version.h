// Firmware version (independent of the protocol version in protocol.h). 0.2.0 added the ramp
// signal (docs/protocol.md section 4.1).
#ifndef LOOPBOOK_CORE_VERSION_H
#define LOOPBOOK_CORE_VERSION_H

#define LOOPBOOK_FW_MAJOR 0
#define LOOPBOOK_FW_MINOR 2
#define LOOPBOOK_FW_PATCH 0

#endif
