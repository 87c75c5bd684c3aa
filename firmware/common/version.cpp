// The firmware version, broadcast in the version message.
#include "firmware/common/version.hpp"
