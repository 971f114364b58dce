"""The base of aerojax's result statuses: integer codes that travel through jit/vmap."""

import enum


class StatusCode(enum.IntEnum):
    """An integer status with a readable lower-case ``label``."""

    @property
    def label(self) -> str:
        return self.name.lower()
