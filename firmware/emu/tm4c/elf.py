"""A small ELF32 little-endian reader: the loadable segments and the symbol table.

Only what the emulator needs (System V gABI, "ELF Header" and "Program Header"): PT_LOAD segments
are copied to their physical address (LMA: flash for .text/.rodata and the .data image), and the
symbol table gives names to addresses for the fault report.
"""
import struct


class ElfError(Exception):
    """The file is not a 32-bit little-endian ARM ELF executable."""


PT_LOAD = 1
EM_ARM = 40
SHT_SYMTAB = 2


def read_elf(path):
    """Returns (segments, symbols): segments is a list of (paddr, bytes) with the file image
    padded with zeros to p_memsz; symbols maps name -> address."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x7fELF" or data[4] != 1 or data[5] != 1:
        raise ElfError(f"{path} is not a 32-bit little-endian ELF file: build the firmware with "
                       "`cargo build --release` in firmware/")
    (e_type, e_machine, _ver, _entry, e_phoff, e_shoff, _flags, _ehsize, e_phentsize, e_phnum,
     e_shentsize, e_shnum, _shstrndx) = struct.unpack_from("<HHIIIIIHHHHHH", data, 16)
    if e_machine != EM_ARM:
        raise ElfError(f"{path} is not an ARM ELF file (e_machine {e_machine})")
    segments = []
    for i in range(e_phnum):
        (p_type, p_offset, _vaddr, p_paddr, p_filesz, p_memsz, _pflags, _align) = struct.unpack_from(
            "<IIIIIIII", data, e_phoff + i * e_phentsize)
        if p_type == PT_LOAD and p_memsz > 0:
            image = data[p_offset:p_offset + p_filesz] + bytes(p_memsz - p_filesz)
            segments.append((p_paddr, image))
    symbols = {}
    sections = [struct.unpack_from("<IIIIIIIIII", data, e_shoff + i * e_shentsize) for i in range(e_shnum)]
    for sh in sections:
        if sh[1] == SHT_SYMTAB:
            strtab = sections[sh[6]]
            for off in range(sh[4], sh[4] + sh[5], 16):
                st_name, st_value, _size, _info, _other, _shndx = struct.unpack_from("<IIIBBH", data, off)
                if st_name:
                    s = strtab[4] + st_name
                    name = data[s:data.index(b"\0", s)].decode("utf-8", "replace")
                    symbols[name] = st_value
    return segments, symbols
