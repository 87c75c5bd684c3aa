# Hardware abstraction: CAN frames, the CanBus and Clock interfaces and their backends.
