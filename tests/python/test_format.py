"""docs/FORMAT.md against the files granvox writes. FORMAT.md's tables of a packing group, of a
moduli group and of a tessellation's field table list every object with its HDF5 type (and
shape), or its field kind; each test writes files with the CLI and checks, both ways, that every
object a file holds is listed with that type, and that every object listed for that kind of
file (boundary, protocol, method) is in it. The JSON of the same fields is checked against the
kinds too."""
import json
import os
import re

import h5py
import numpy as np
import pytest

from conftest import SOURCE


def parse_tables():
    """The markdown tables of FORMAT.md as lists of rows (dicts by header), keyed by a name of
    their first row's first cell."""
    text = open(os.path.join(SOURCE, "docs", "FORMAT.md")).read()
    tables, rows, header = [], None, None
    for line in text.splitlines():
        if not line.startswith("|"):
            if rows is not None:
                tables.append(rows)
            rows = header = None
            continue
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        if header is None:
            header, rows = cells, []
        elif not set("".join(cells)) <= set("-:"):
            row = dict(zip(header, cells))
            row["names"] = re.findall(r"`([^`]+)`", cells[0])
            rows.append(row)
    if rows is not None:
        tables.append(rows)

    def table_with(name):
        found = [t for t in tables if any(name in r["names"] for r in t)]
        assert len(found) == 1, name
        return found[0]

    return {"packing": table_with("@n_grains"), "moduli": table_with("method_description"),
            "tessellate": table_with("C_reference")}


TABLES = parse_tables()


def packing_objects(g):
    """Every object of packing group g under the names FORMAT.md gives them: `name` (dataset),
    `@name` (attribute), `sub@name` (attribute of a subgroup), `sub/name` (dataset of a subgroup),
    `sub/` (a group the table describes elsewhere) -> the h5py object or attribute value."""
    out = {"@" + k: v for k, v in g.attrs.items()}
    for name, obj in g.items():
        if isinstance(obj, h5py.Dataset):
            out[name] = obj
        elif name in ("protocol_parameters", "results", "mesh"):
            out.update({name + "@" + k: v for k, v in obj.attrs.items()})
            out.update({name + "/" + k: d for k, d in obj.items()})
        else:
            out[name + "/"] = obj
    return out


HDF5_TYPES = {"float64": np.float64, "int64": np.int64}


def check_packing_object(name, value, row):
    kind = row["type"]
    if kind == "group":
        assert isinstance(value, h5py.Group), name
        return
    if isinstance(value, h5py.Dataset):
        assert row["shape"].startswith("["), (name, "a dataset, documented as an attribute")
        assert value.ndim == row["shape"].count(",") + 1, (name, value.shape, row["shape"])
        assert value.dtype == HDF5_TYPES[kind], (name, value.dtype, kind)
    else:
        assert row["shape"] == "", (name, "an attribute, documented as a dataset")
        if kind == "string":
            assert isinstance(value, (str, bytes)), (name, type(value))
        else:
            assert np.asarray(value).dtype == HDF5_TYPES[kind], (name, np.asarray(value).dtype)


def text(v):
    return v.decode() if isinstance(v, bytes) else v


def required(row, context):
    """Whether a row's object must be in a file of this context, by the scope its meaning opens
    with ("walls only: ...", "flex only: ...", ...)."""
    meaning = row["meaning"]
    context = {"boundary": None, "protocol": None, "lattice": False, **context}
    scopes = {"walls only": context["boundary"] != "pbc",
              "flex only": context["boundary"] == "flex",
              "tessellations only": context["lattice"],
              "optional": False,
              "paper and fast protocols": context["protocol"] in ("paper", "fast"),
              "enthalpy protocol": context["protocol"] == "enthalpy",
              "finite only": context.get("method") == "finite"}
    for scope, applies in scopes.items():
        if meaning.startswith(scope):
            return applies
    return True


def check_packing_group(g, both_ways=True):
    rows = {n: r for r in TABLES["packing"] for n in r["names"]}
    objects = packing_objects(g)
    for name, value in objects.items():
        assert name in rows, f"{g.name}: '{name}' is not in FORMAT.md's packing table"
        check_packing_object(name, value, rows[name])
    if both_ways:
        context = {"boundary": text(g.attrs["boundary"]), "protocol": text(g.attrs["protocol"]),
                   "lattice": "lattice" in g.attrs}
        for name, row in rows.items():
            if required(row, context):
                assert name in objects, f"{g.name}: FORMAT.md lists '{name}', the file lacks it"


def kinds_of(row):
    """The kind of each name of a field row ("flag, number, count" gives one per name)."""
    kinds = [k.strip() for k in re.sub(r"\[[^]]*\]", "", row["kind"]).split(",")]
    return kinds if len(kinds) == len(row["names"]) else [kinds[0]] * len(row["names"])


def field_rows(table):
    return {n: (k, r) for r in TABLES[table] for n, k in zip(r["names"], kinds_of(r))}


def check_field_group(g, table, context, extra=()):
    """A group written from a field table (io/fields.hpp: write_fields) against FORMAT.md."""
    rows = field_rows(table)
    names = set(g.attrs) | set(g)
    for name in names - set(extra):
        assert name in rows, f"{g.name}: '{name}' is not in FORMAT.md's {table} table"
        kind, _ = rows[name]
        value = g[name] if name in g else g.attrs[name]
        if kind in ("matrix", "vector", "count list"):
            assert isinstance(value, h5py.Dataset), (name, kind)
            assert value.ndim == (2 if kind == "matrix" else 1), (name, value.shape)
            assert value.dtype == (np.int64 if kind == "count list" else np.float64), name
        elif kind in ("text", "text list"):
            assert isinstance(value, (str, bytes)), (name, kind, value)
        else:
            dtype = np.asarray(value).dtype
            assert dtype == (np.float64 if kind == "number" else np.int64), (name, kind, dtype)
            if kind == "flag":
                assert value in (0, 1), (name, value)
    for name, (_, row) in rows.items():
        if required(row, context):
            assert name in names, f"{g.name}: FORMAT.md lists '{name}', the file lacks it"


def check_field_json(j, table, context):
    """The JSON of the same field table: each kind as io/fields.hpp writes it, every field the
    table lists for this context present."""
    rows = field_rows(table)
    for name, (kind, row) in rows.items():
        if name not in j:
            assert not required(row, context), f"FORMAT.md lists '{name}', the JSON lacks it"
            continue
        v = j[name]
        if kind == "count":
            assert isinstance(v, int) and not isinstance(v, bool), (name, v)
        elif kind == "flag":
            assert isinstance(v, bool), (name, v)
        elif kind == "number":
            assert v is None or isinstance(v, float), (name, v)
        elif kind == "text":
            assert isinstance(v, str), (name, v)
        elif kind == "count list":
            assert all(isinstance(e, int) and not isinstance(e, bool) for e in v), (name, v)
        elif kind in ("text list", "vector", "matrix"):
            assert isinstance(v, list), (name, v)


@pytest.fixture(scope="module")
def files(cli, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("format")
    made = {}

    def jam(name, *args):
        r = cli.run("jam", *args, "--out", tmp / (name + ".h5"))
        assert r.returncode == 0, r.stderr
        made[name] = tmp / (name + ".h5")

    jam("pbc3", "--dim", 3, "--n", 16, "--pressure", 1e-3, "--protocol", "paper")
    jam("enthalpy2", "--dim", 2, "--n", 16, "--pressure", 1e-3, "--protocol", "enthalpy")
    jam("flex2", "--dim", 2, "--n", 6, "--pressure", 1e-2, "--boundary", "flex",
        "--protocol", "fast", "--minimizer", "newton")
    jam("flex3", "--dim", 3, "--n", 6, "--pressure", 1e-2, "--boundary", "flex",
        "--protocol", "fast", "--minimizer", "newton")
    for seed in (1, 2):
        jam(f"fix2-{seed}", "--dim", 2, "--n", 12, "--pressure", 6.944444e-3, "--boundary",
            "fix", "--protocol", "fast", "--minimizer", "newton", "--seed", seed)
    for name in ("pbc3", "flex2"):
        for method in ("linear", "finite"):
            r = cli.run("moduli", "--in", made[name], "--method", method, "--out")
            assert r.returncode == 0, r.stderr
    made["tess"] = tmp / "tess.h5"
    r = cli.run("tessellate", "--library", made["fix2-1"], "--library", made["fix2-2"],
                "--assign", "layers", "--free-exterior", 1, "--json", "--out", made["tess"])
    assert r.returncode == 0, r.stderr
    made["tess.json"] = json.loads(r.stdout)
    return made


@pytest.mark.parametrize("name", ["pbc3", "enthalpy2", "flex2", "flex3", "fix2-1"])
def test_packing_groups_match_the_table(files, name):
    with h5py.File(files[name]) as f:
        check_packing_group(f["packing"])


def test_a_tessellation_record_matches_the_tables(files):
    with h5py.File(files["tess"]) as f:
        g = f["tessellation"]
        # a tessellation was not jammed: no protocol parameters; every object it has is listed
        check_packing_group(g, both_ways=False)
        check_field_group(g["tessellate"], "tessellate", {})
        check_field_group(g["moduli/linear"], "moduli", {"method": "linear"})
        assert g["mesh"].attrs["eps_theta"] == 0  # 2D: its hinges carry no energy
    check_field_json(files["tess.json"], "tessellate", {})
    check_field_json(files["tess.json"]["moduli"], "moduli", {"method": "linear"})


@pytest.mark.parametrize("name", ["pbc3", "flex2"])
@pytest.mark.parametrize("method", ["linear", "finite"])
def test_moduli_groups_match_the_table(cli, files, name, method):
    with h5py.File(files[name]) as f:
        check_field_group(f["packing/moduli/" + method], "moduli", {"method": method})
    j = cli.json("moduli", "--in", files[name], "--method", method)
    check_field_json(j, "moduli", {"method": method})
