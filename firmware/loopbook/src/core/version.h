// Firmware version (independent of the protocol version in protocol.h).
#ifndef LOOPBOOK_CORE_VERSION_H
#define LOOPBOOK_CORE_VERSION_H

#define LOOPBOOK_FW_MAJOR 0
#define LOOPBOOK_FW_MINOR 1
#define LOOPBOOK_FW_PATCH 0

#endif
