"""The magnetic gripper over UART (SPEC §4, thesis §4.4–4.5): protocol, client, flashing, tuning, emulator."""

from .device import DeviceError, Gripper, PortGone, Sample, Status
from .emulator import Emulator
from .flashing import FlashFailed, FlashReport, flash
from .image import Image, load_image, parse_intel_hex, to_intel_hex
from .protocol import Decoder, Frame, Thresholds, encode
from .ports import find_port, list_ports

__all__ = ["Decoder", "DeviceError", "Emulator", "FlashFailed", "FlashReport", "Frame", "Gripper", "Image",
           "PortGone", "Sample", "Status", "Thresholds", "encode", "find_port", "flash", "list_ports",
           "load_image", "parse_intel_hex", "to_intel_hex"]
