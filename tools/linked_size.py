"""The bytes of code and constants (.text and .rodata) that a linked program takes from one
library, read from the GNU linker's map: ``python3 tools/linked_size.py MAP LIBRARY``.

Prints one line: the total and, per object of the library, what the linker kept (with
--gc-sections, only the sections something references)."""
import re
import sys


def library_share(map_path, library):
    """Bytes of .text* and .rodata* sections kept from each object of library.

    Parameters
    ----------
    map_path : str
        A map written by ``ld -Map``.
    library : str
        The archive's file name as the map names it (e.g. ``libgis.a``).

    Returns
    -------
    dict
        Object name to bytes.
    """
    with open(map_path) as fh:
        lines = fh.read().split("\n")
    start = next(k for k, ln in enumerate(lines) if ln.startswith("Linker script and memory map"))
    share, pending = {}, False
    for ln in lines[start:]:
        # a long section name puts its address, size and source on the next line
        one = re.match(r"^ \.(?:text|rodata)\S*\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S+)", ln)
        if one is None and pending:
            one = re.match(r"^\s+0x[0-9a-f]+\s+0x([0-9a-f]+)\s+(\S+)", ln)
        pending = re.match(r"^ \.(?:text|rodata)\S*\s*$", ln) is not None
        if one and library in one.group(2):
            obj = one.group(2).split("(")[-1].rstrip(")")
            share[obj] = share.get(obj, 0) + int(one.group(1), 16)
    return share


def main(argv):
    """Print the share of argv[2] in the map argv[1]; 0, or 2 on a usage error."""
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    share = library_share(argv[1], argv[2])
    parts = ", ".join(f"{k} {v}" for k, v in sorted(share.items(), key=lambda kv: -kv[1]))
    print(f"linked from {argv[2]}: {sum(share.values())} bytes of text and constants ({parts})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
