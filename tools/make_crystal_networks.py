#!/usr/bin/python3
"""Write data/crystal_networks_2015.json.gz: the structures of the 452 cubic crystals of the
de Jong et al. 2015 DFT database and the bonds CrystalNN finds in them, from which granvox builds
the paper's crystal spring networks (Appendix D; `granvox crystal-networks`).

Usage (from the repository root):
    /usr/bin/python3 tools/make_crystal_networks.py --source FULL.json.gz [--output PATH]
                                                    [--check] [--supercell-check N]

FULL.json.gz is matminer's elastic_tensor_2015.json.gz (the same source and checksum as
tools/make_crystal_extract.py; data/README.md). For every cubic record (space group 195-230), in the
source's order, the tool keeps the unit cell as pymatgen stores it (lattice rows in Angstrom,
species, fractional coordinates exactly as given) and each site's CrystalNN neighbour list
(pymatgen.analysis.local_env.CrystalNN with its defaults, run offline on the unit cell): entries
[site i, site j, image n1 n2 n3, weight], meaning that i is bonded to j seen at fractional
position frac_j + n. Every entry is checked: the distance |L^T (frac_j + n - frac_i)| equals the
one CrystalNN reports to 1e-9 Angstrom.

The lists are directed: CrystalNN may list j among i's neighbours without listing i among j's.
granvox takes their union or their intersection (`--bonds`), and replicates the unit cell into the
2x2x2 supercell the paper uses. --supercell-check N also runs CrystalNN on the 2x2x2 supercell
(the paper's literal route) of the first N cubic crystals (0: none, -1: all) and reports whether
its lists are the unit cell's replicated; it writes nothing about them. --check rebuilds the file
in memory and exits 1 unless its bytes equal those at --output. Output: gzip (mtime 0, no file
name), fixed key order and separators, floats as Python writes them (they read back exactly).
"""

import argparse
import gzip
import hashlib
import json
import os
import sys
import time
import warnings

import data_file

SOURCE_SHA256 = "8c3b342f75da7e7baa1b769b59554485fd647f4cb1da9318d0d1ba3b3b838183"


def cubic_records(table):
    pos = {name: i for i, name in enumerate(table["columns"])}
    for row in table["data"]:
        if 195 <= row[pos["space_group"]] <= 230:
            yield {c: row[pos[c]] for c in ("material_id", "formula", "space_group", "structure")}


def neighbour_lists(structure, cnn):
    """Each site's CrystalNN list as [i, j, n1, n2, n3, weight], checked against the distance."""
    import numpy as np
    lattice = structure.lattice.matrix  # rows: lattice vectors
    frac = structure.frac_coords
    entries = []
    for i in range(len(structure)):
        for nn in cnn.get_nn_info(structure, i):
            j = int(nn["site_index"])
            n = [int(round(v)) for v in nn["image"]]
            r = (frac[j] + np.array(n) - frac[i]) @ lattice
            if abs(np.linalg.norm(r) - nn["site"].nn_distance) > 1e-9:
                raise SystemExit(f"{structure.formula}: site {i} -> {j} image {n}: distance "
                                 f"{np.linalg.norm(r)} against CrystalNN's {nn['site'].nn_distance}")
            entries.append([i, j, n[0], n[1], n[2], float(nn["weight"])])
    return entries


def supercell_matches(structure, entries, cnn):
    """Whether CrystalNN on the 2x2x2 supercell lists exactly the unit cell's lists replicated."""
    import numpy as np
    sc = structure.copy()
    sc.make_supercell([2, 2, 2])
    unit = {}
    for i, j, a, b, c, _ in entries:
        unit.setdefault(i, set()).add((j, a, b, c))
    # supercell site -> (unit site, cell): 2 frac_super = frac_unit + cell
    owner = []
    for f in sc.frac_coords:
        best = None
        for s, g in enumerate(structure.frac_coords):
            d = 2 * f - g
            if np.allclose(d, np.round(d), atol=1e-6):
                best = (s, tuple(int(round(v)) for v in d))
                break
        if best is None:
            raise SystemExit(f"{structure.formula}: a supercell site matches no unit-cell site")
        owner.append(best)
    for k in range(len(sc)):
        s, cell = owner[k]
        got = set()
        for nn in cnn.get_nn_info(sc, k):
            t, tcell = owner[int(nn["site_index"])]
            n = [tcell[a] + 2 * int(round(nn["image"][a])) - cell[a] for a in range(3)]
            got.add((t, n[0], n[1], n[2]))
        if got != unit.get(s, set()):
            return False
    return True


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, help="the full database (gzip JSON)")
    parser.add_argument("--output", default=os.path.join("data", "crystal_networks_2015.json.gz"))
    parser.add_argument("--check", action="store_true",
                        help="compare with --output instead of writing it")
    parser.add_argument("--supercell-check", type=int, default=0,
                        help="also run CrystalNN on the 2x2x2 supercells of the first N crystals")
    args = parser.parse_args(argv)

    warnings.filterwarnings("ignore")  # CrystalNN's notes on missing oxidation states
    import pymatgen
    from importlib.metadata import version
    from pymatgen.analysis.local_env import CrystalNN
    from pymatgen.core import Structure

    with open(args.source, "rb") as f:
        raw = f.read()
    digest = hashlib.sha256(raw).hexdigest()
    if digest != SOURCE_SHA256:
        sys.exit(f"{args.source}: sha256 {digest}, expected {SOURCE_SHA256}")
    table = json.loads(gzip.decompress(raw).decode("utf-8"))

    cnn = CrystalNN()
    crystals, checked, matched = [], 0, 0
    start = time.time()
    for k, rec in enumerate(cubic_records(table)):
        s = Structure.from_dict(rec["structure"])
        entries = neighbour_lists(s, cnn)
        crystals.append({
            "material_id": rec["material_id"],
            "formula": rec["formula"],
            "space_group": rec["space_group"],
            "lattice": [list(map(float, row)) for row in s.lattice.matrix],
            "species": [site.species_string for site in s],
            "frac": [list(map(float, f)) for f in s.frac_coords],
            "neighbours": entries,
        })
        if args.supercell_check < 0 or k < args.supercell_check:
            checked += 1
            same = supercell_matches(s, entries, cnn)
            matched += same
            if not same:
                print(f"supercell differs: {rec['material_id']} {rec['formula']}", file=sys.stderr)
    doc = {
        "source": "de Jong et al., Sci. Data 2, 150009 (2015), matminer elastic_tensor_2015 "
                  "(CC BY 4.0); cubic records, structures as stored",
        "source_sha256": SOURCE_SHA256,
        "bonding": f"pymatgen {version('pymatgen')} CrystalNN() defaults, unit cell",
        "neighbour_columns": ["i", "j", "n1", "n2", "n3", "weight"],
        "crystals": crystals,
    }
    packed = data_file.pack(doc)
    entries = sum(len(c["neighbours"]) for c in crystals)
    summary = (f"{len(crystals)} cubic crystals, {entries} neighbour entries, {len(packed)} bytes, "
               f"sha256 {hashlib.sha256(packed).hexdigest()} ({time.time() - start:.0f} s)")
    if checked:
        summary += f"; supercell CrystalNN equals the replicated unit cell in {matched} of {checked}"
    data_file.write_or_check(args.output, packed, args.check,
                             f"the one rebuilt from {args.source}", summary)

if __name__ == "__main__":
    main(sys.argv[1:])
