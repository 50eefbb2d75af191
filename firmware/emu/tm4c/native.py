"""Unicorn callbacks registered through the C API directly (uc_hook_add, uc_mmio_map), without
the Python binding's per-call wrapper: the block hook and the register reads/writes are the
emulator's hot path. An exception in a callback is kept and stops the emulation, as the
binding's own wrapper does."""
import ctypes

from unicorn import UC_HOOK_BLOCK, UcError
from unicorn.unicorn_py3.unicorn import (HOOK_CODE_CFUNC, MMIO_READ_CFUNC, MMIO_WRITE_CFUNC, uc_hook_h,
                                        uclib)


class Native:
    def __init__(self, uc):
        self.uc = uc
        self.h = uc._uch
        self.keep = []
        self.exception = None

    def stop(self):
        uclib.uc_emu_stop(self.h)

    def _guard(self, e):
        if self.exception is None:
            self.exception = e
        uclib.uc_emu_stop(self.h)

    def hook_block(self, fn):
        def cb(_h, address, size, _ud):
            try:
                fn(address, size)
            except BaseException as e:  # noqa: BLE001 - reported after the run
                self._guard(e)
        fp = HOOK_CODE_CFUNC(cb)
        self.keep.append(fp)
        handle = uc_hook_h()
        st = uclib.uc_hook_add(self.h, ctypes.byref(handle), UC_HOOK_BLOCK, fp,
                               ctypes.c_void_p(0), ctypes.c_uint64(1), ctypes.c_uint64(0))
        if st != 0:
            raise UcError(st)

    def mmio(self, address, size, rd, wr):
        def rcb(_h, offset, sz, _ud):
            try:
                return rd(offset, sz)
            except BaseException as e:  # noqa: BLE001
                self._guard(e)
                return 0

        def wcb(_h, offset, sz, value, _ud):
            try:
                wr(offset, sz, value)
            except BaseException as e:  # noqa: BLE001
                self._guard(e)
        rp, wp = MMIO_READ_CFUNC(rcb), MMIO_WRITE_CFUNC(wcb)
        self.keep += [rp, wp]
        st = uclib.uc_mmio_map(self.h, address, size, rp, None, wp, None)
        if st != 0:
            raise UcError(st)
