# Target images run under qemu-system-arm (filled in by the target-emulation work).
