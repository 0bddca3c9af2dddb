"""The device edge: the wire protocol, the serial link and the binary and text decoders."""
