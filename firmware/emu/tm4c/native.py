"""Unicorn callbacks registered through the C API directly (uc_hook_add, uc_mmio_map), without
the Python binding's per-call wrapper: the block hook and the register reads/writes are the
emulator's hot path. An exception in a callback is kept and stops the emulation, as the
binding's own wrapper does."""
import ctypes
import hashlib
import os
import shutil
import subprocess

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


CODE_HALFWORDS = 0x40000 // 2


class ClockStruct(ctypes.Structure):
    """Mirror of `struct clock` in native/blockclock.c."""
    _fields_ = [("cycles", ctypes.c_uint64), ("ticks", ctypes.c_uint64), ("tpc", ctypes.c_uint64),
                ("stop_ticks", ctypes.c_uint64), ("blocks", ctypes.c_uint64),
                ("cur_block", ctypes.c_uint64), ("hang_at", ctypes.c_uint64),
                ("mem_read", ctypes.c_void_p), ("reg_read", ctypes.c_void_p),
                ("reg_write", ctypes.c_void_p), ("emu_stop", ctypes.c_void_p),
                ("info", ctypes.c_uint16 * CODE_HALFWORDS), ("size", ctypes.c_uint16 * CODE_HALFWORDS)]


HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join(HERE, "..", "native", "blockclock.c")
BUILD_DIR = os.path.join(HERE, "..", "..", "target", "emu")


def load_block_clock():
    """Compiles native/blockclock.c with the system C compiler (once; cached under
    firmware/target/emu by the source's hash) and loads it. Returns (library, None) or
    (None, reason) when there is no compiler, in which case the Python block hook is used."""
    if os.environ.get("IMU_EMU_PYTHON_HOOK"):
        return None, "IMU_EMU_PYTHON_HOOK set"
    try:
        src = open(SOURCE, "rb").read()
    except OSError as e:
        return None, str(e)
    digest = hashlib.sha256(src).hexdigest()[:16]
    so = os.path.join(BUILD_DIR, f"blockclock-{digest}.so")
    if not os.path.exists(so):
        cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
        if not cc:
            return None, "no C compiler (cc)"
        os.makedirs(BUILD_DIR, exist_ok=True)
        tmp = f"{so}.{os.getpid()}.tmp"
        r = subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", tmp, SOURCE],
                           capture_output=True, text=True)
        if r.returncode != 0:
            return None, f"cc failed: {r.stderr.strip()[:200]}"
        os.replace(tmp, so)
    try:
        return ctypes.CDLL(so), None
    except OSError as e:
        return None, str(e)


def install_block_clock(native, lib, st):
    """Registers the C block hook on the clock struct `st`."""
    st.mem_read = ctypes.cast(uclib.uc_mem_read, ctypes.c_void_p).value
    st.reg_read = ctypes.cast(uclib.uc_reg_read, ctypes.c_void_p).value
    st.reg_write = ctypes.cast(uclib.uc_reg_write, ctypes.c_void_p).value
    st.emu_stop = ctypes.cast(uclib.uc_emu_stop, ctypes.c_void_p).value
    fp = ctypes.cast(lib.block_hook, ctypes.c_void_p)
    handle = uc_hook_h()
    rc = uclib.uc_hook_add(native.h, ctypes.byref(handle), UC_HOOK_BLOCK, fp,
                           ctypes.c_void_p(ctypes.addressof(st)), ctypes.c_uint64(1), ctypes.c_uint64(0))
    if rc != 0:
        raise UcError(rc)
    native.keep += [st, lib, fp]
