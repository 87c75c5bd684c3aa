# The CAN database and the C++ generated from it (see tools/dbcgen).
