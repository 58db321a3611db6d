"""Long calls from Python: they release the GIL, stop on Ctrl-C, and leak neither references nor
memory over 10^4 calls."""
import gc
import os
import signal
import sys
import threading
import time
import tracemalloc

import numpy as np
import pytest

LONG_JAM = dict(dim=3, n=1024, pressure=1e-7, protocol="paper")  # minutes, unless stopped


def test_long_calls_release_the_gil(gv):
    p = gv.jam(dim=2, n=16, pressure=1e-3, protocol="fast")
    done = threading.Event()
    result = {}

    def work():
        try:
            result["packings"] = [gv.jam(dim=2, n=64, pressure=1e-6, protocol="fast", seed=s)
                                  for s in (1, 2)]
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while not done.is_set():           # Python code keeps running beside the C++ call
        ticks += 1
        p.n
    t.join()
    assert len(result["packings"]) == 2
    assert ticks > 1000, ticks


def test_ctrl_c_stops_a_long_call(gv):
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        gv.jam(**LONG_JAM)
    elapsed = time.monotonic() - t0
    timer.cancel()
    assert elapsed < 10, elapsed       # stopped, not finished (the jam takes minutes)
    # the module works on: the hook is gone and the next call runs to its end
    p = gv.jam(dim=2, n=16, pressure=1e-3, protocol="fast")
    assert p.pressure() > 0


def test_ctrl_c_stops_a_threaded_run_and_keeps_its_parts(gv, tmp_path):
    """granvox.run on 2 threads: Ctrl-C ends the calling thread's member at once and the other
    thread's at its next evaluation; KeyboardInterrupt, the parts already written kept for
    resume."""
    config = {"dimension": 2, "n": [16, 2048], "seeds": {"count": 2},
              "pressures": {"min": 1e-7, "max": 1e-2, "count": 30}, "protocol": "paper"}
    out = str(tmp_path / "run.h5")
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        gv.run(config, out=out, threads=2)   # the N = 2048 members take minutes each
    elapsed = time.monotonic() - t0
    timer.cancel()
    assert elapsed < 20, elapsed
    assert not (tmp_path / "run.h5").exists() and (tmp_path / "run.h5.parts").is_dir()
    assert not list((tmp_path / "run.h5.parts").glob("N002048*"))  # nothing of a stopped member


def test_ctrl_c_stops_a_minimisation_and_keeps_the_state(gv):
    p, = [gv.jam(dim=3, n=16, pressure=1e-3, protocol="fast")]
    rng = np.random.default_rng(0)
    L = (4096 * np.pi / 6 / 0.9) ** (1 / 3)   # phi = 0.9: jammed, forces never vanish
    big = gv.periodic_packing(np.eye(3) * L, np.full(4096, 0.5), rng.uniform(0, L, (4096, 3)))
    x0 = big.positions.copy()
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        big.minimize(tol=1e-300, max_iterations=10**9)   # never converges
    timer.cancel()
    assert np.all(np.isfinite(big.positions)) and not np.array_equal(big.positions, x0)
    assert np.isfinite(big.energy()) and p.energy() > 0


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_reference_or_memory_leak_over_many_calls(gv):
    p = gv.jam(dim=2, n=16, pressure=1e-3, protocol="fast")
    rng = np.random.default_rng(1)
    big = gv.periodic_packing(np.eye(2) * 40, np.full(1024, 0.5), rng.uniform(0, 40, (1024, 2)))
    C, _, _ = gv.random_elastic_tensors(3, 0.5, count=8, seed=1)

    def calls():
        p.energy()
        p.forces()
        p.positions
        p.contacts()
        big.forces()
        gv.anisotropy(C)
        try:
            gv.jam(dim=2, n=3, pressure=1e-3)
        except ValueError:
            pass
        try:
            gv.read_packing("/nonexistent.h5")
        except gv.InputError:
            pass

    for _ in range(500):    # warm up (allocator pools; ctest keeps ASan's quarantine small)
        calls()
    gc.collect()
    refs = (sys.getrefcount(p), sys.getrefcount(big), sys.getrefcount(C))
    rss0 = rss_bytes()
    tracemalloc.start()
    t0 = tracemalloc.get_traced_memory()[0]
    for _ in range(10_000):
        calls()
    gc.collect()
    grown = tracemalloc.get_traced_memory()[0] - t0
    tracemalloc.stop()
    assert (sys.getrefcount(p), sys.getrefcount(big), sys.getrefcount(C)) == refs
    assert grown < 1 << 20, grown                    # Python objects: numpy arrays, dicts
    # C++ memory: big.forces() alone allocates 16 KiB a call, 160 MB if it leaked
    assert rss_bytes() - rss0 < 32 << 20, rss_bytes() - rss0


FULL_DISK = r"""
import resource, sys
import granvox
p = granvox.jam(dim=3, n=64, pressure=1e-3, seed=1)
soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
resource.setrlimit(resource.RLIMIT_FSIZE, (4096, hard))  # a disk that is full after 4 kB
for attempt in range(2):
    try:
        p.save(sys.argv[1] + "/full.h5")
        sys.exit("the save should have failed")
    except granvox.OutputError as e:
        print("refused:", e)
resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
p.save(sys.argv[1] + "/ok.h5")
print("saved")
"""


def test_a_refused_write_leaves_the_interpreter_whole(tmp_path):
    """A save that the disk refuses (RLIMIT_FSIZE; Python ignores SIGXFSZ) raises OutputError,
    leaves no file behind, the next save works, and the interpreter exits 0: HDF5 1.10 crashed
    at exit on a file whose close had failed (io/hdf5.hpp, handle::reset)."""
    import subprocess
    r = subprocess.run([sys.executable, "-c", FULL_DISK, str(tmp_path)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, (r.returncode, r.stdout, r.stderr[-2000:])
    assert r.stdout.count("refused:") == 2 and "saved" in r.stdout
    assert sorted(f.name for f in tmp_path.iterdir()) == ["ok.h5"]


def test_version_is_the_cli_version(gv, cli):
    """granvox.__version__ names the same build as `granvox --version` ("granvox X.Y.Z")."""
    r = cli.run("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "granvox " + gv.__version__, (r.stdout, gv.__version__)


def test_default_install_dir_is_on_the_interpreter_path():
    """`cmake --install` puts the module where this interpreter looks (GRANVOX_PYTHON_SITE:
    CMAKE_INSTALL_PREFIX / GRANVOX_PYTHON_INSTALL_DIR of this tree)."""
    site = os.environ.get("GRANVOX_PYTHON_SITE")
    if not site:
        pytest.skip("GRANVOX_PYTHON_SITE is set by ctest")
    import subprocess
    path = subprocess.run([sys.executable, "-S", "-c", "import site, sys; site.main(); "
                           "print('\\n'.join(sys.path))"], capture_output=True, text=True,
                          env={"PATH": os.environ.get("PATH", "")}).stdout.split()
    assert os.path.normpath(site) in map(os.path.normpath, path), (site, path)
