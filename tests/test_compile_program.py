"""cnnum compile: the program is ordinary, chip constraints are errors or asked-for changes."""

import warnings

import numpy as np
import pytest

from cnnum import backends, data
from cnnum.cli.main import main
from cnnum.compile import CompileError, CompileWarning, compile_controller
from cnnum.compile import harness as hmod
from cnnum.isa import assemble
from cnnum.isa.disasm import disassemble
from cnnum.isa.image import read_image
from cnnum.machine import Machine
from cnnum.robot import load_controller_file
from cnnum.robot.controller import cnn_controller, cpg_controller, genes_of
from cnnum.robot.episode import DirectBrain as Brain
from cnnum.robot.files import ControllerFile


@pytest.fixture(scope="module")
def evolved():
    return load_controller_file(data.path("sim", "evolved_v1.yaml"))


def variant(cfile, **changes):
    ctrl = cfile.controller
    g1, g2 = genes_of(ctrl, "cnn1"), genes_of(ctrl, "cnn2")
    g1 = changes.pop("cnn1", g1)
    return ControllerFile(cnn_controller(g1, g2, arrangement=ctrl.arrangement,
                                         tau_s=ctrl.tau_s, euler_steps=ctrl.euler_steps),
                          cfile.simulation, cfile.seed)


@pytest.mark.parametrize("chip", ["ideal", "castle12"])
def test_program_assembles_disassembles_and_runs(evolved, chip):
    c = compile_controller(evolved, chip)
    again = assemble(c.source, "x.cnnasm", chip=chip)
    assert again.to_bytes() == c.program.to_bytes()
    assert assemble(disassemble(c.program), "d.cnnasm", chip=chip).to_bytes() \
        == c.program.to_bytes()
    m = Machine(c.program, chip)
    for name in ("x0_cnn1", "x0_cnn2", "sensors"):
        m.bind(name, np.zeros(6))
    assert m.run() == "yield" and m.run() == "yield"
    assert m.output("internal").shape == (6,) and m.output("external").shape == (6,)


def test_ticks_match_the_direct_brain_bit_for_bit_on_ideal(evolved):
    from cnnum.compile.brain import ProgramController

    c = compile_controller(evolved, "ideal@1")   # v1: Euler networks, as the v1 controller
    pc = ProgramController(c.program, hmod.from_controller_file(evolved), "ideal@1")
    direct = Brain(evolved.controller, evolved.simulation.control_hz, 3)
    program = pc.make_brain(evolved.simulation.control_hz, 3)
    rng = np.random.default_rng(0)
    for _ in range(50):
        s = rng.uniform(-1, 1, 6)
        np.testing.assert_array_equal(program.tick(s), direct.tick(s))


def test_cpg_compiles_couplings_as_layer_inputs():
    from cnnum.compile.brain import ProgramController
    from cnnum.robot.config import Simulation

    f = ControllerFile(cpg_controller(), Simulation(), 2)
    c = compile_controller(f, "ideal@1")
    assert "cpg1: CPG1 <- cpg2" in c.source and "SCALE" in c.source
    pc = ProgramController(c.program, hmod.from_controller_file(f), "ideal@1")
    direct = Brain(f.controller, 60.0, 2)
    program = pc.make_brain(60.0, 2)
    for _ in range(100):   # same dynamics, terms summed in another order
        np.testing.assert_allclose(program.tick(None), direct.tick(None), atol=1e-12)


def test_exec_runs_the_compiled_program(evolved, tmp_path, capsys):
    prog = tmp_path / "hexapod.cnnasm"
    assert main(["compile", str(data.path("sim", "evolved_v1.yaml")), "--chip", "castle12",
                 "-o", str(prog)]) == 0
    out = capsys.readouterr().out
    assert "changes: none" in out and "CNN2   z" in out and f"wrote {prog}" in out
    zeros = ",".join(["0"] * 6)
    assert main(["exec", str(prog), "--chip", "castle12", "--in", f"sensors={zeros}",
                 "--in", f"x0_cnn1={zeros}", "--in", f"x0_cnn2={zeros}", "--ticks", "2"]) == 0
    assert "internal:" in capsys.readouterr().out
    image = tmp_path / "hexapod.cnnb"
    assert main(["compile", str(data.path("sim", "evolved_v1.yaml")), "--chip", "castle12",
                 "-o", str(image), "--quiet"]) == 0
    assert read_image(image).to_bytes() == assemble(prog.read_text(), "p", chip="castle12") \
        .to_bytes()


def test_harness_round_trips_through_the_header(evolved):
    c = compile_controller(evolved, "ideal", source_name="evolved_v1.yaml")
    h = hmod.parse(c.source)
    assert h == hmod.from_controller_file(evolved, "evolved_v1.yaml")
    np.testing.assert_array_equal(h.x0(np.random.default_rng(4)),
                                  evolved.controller.x0(np.random.default_rng(4)))
    assert h.sim() == evolved.simulation


def test_missing_periodic_boundary_is_an_error_or_an_asked_for_change(evolved):
    with pytest.raises(CompileError, match="no periodic boundary.*--boundary zero-flux"):
        compile_controller(evolved, "ace16k")
    with pytest.warns(CompileWarning, match="dynamics change"):
        c = compile_controller(evolved, "ace16k", boundary="zero-flux")
    assert len(c.changes) == 2 and "boundary: zero-flux" in c.source
    assert "periodic" not in c.source.split(".template")[1]
    with pytest.raises(CompileError, match="supports fixed, zero-flux"):
        compile_controller(evolved, "ace16k", boundary="periodic")


def test_coefficients_out_of_range_error_or_clamped(evolved):
    g = genes_of(evolved.controller, "cnn1").copy()
    g[4] = 30.0      # castle12's range is [-24, 24]
    f = variant(evolved, cnn1=g)
    with pytest.raises(CompileError, match=r"A\[1\]\[1\]=30.*--clamp"):
        compile_controller(f, "castle12")
    with pytest.warns(CompileWarning, match="clamped"):
        c = compile_controller(f, "castle12", clamp=True)
    assert any("A[1][1]=30" in ch for ch in c.changes)


def test_folded_coefficients_that_do_not_fit_the_template_bits(evolved):
    chip = backends.get("castle12", overrides={"fixed.template_bits": 10})  # below 1
    g = genes_of(evolved.controller, "cnn1").copy()
    g[4] = 2.0       # folded centre (1 - h) + 2h = 1.08 at h = 1/12
    f = variant(evolved, cnn1=g)
    with pytest.raises(CompileError, match=r"folded coefficient.*A\[1\]\[1\]=2"):
        compile_controller(f, chip)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompileWarning)
        c = compile_controller(f, chip, clamp=True)
    assert any("folded" in ch for ch in c.changes)
    Machine(c.program, chip)   # loads: what is left fits


def test_control_rate_the_chip_cannot_meet(evolved):
    slow = backends.get("castle12", overrides={"timing.logic_op_s": 0.01})
    with pytest.raises(CompileError, match="per control tick.*60 Hz control"):
        compile_controller(evolved, slow)


def test_array_too_small_and_gain_out_of_range(evolved):
    tiny = backends.get("castle12", overrides={"resources.array": [2, 2]})
    with pytest.raises(CompileError, match="2x3 grid does not fit"):
        compile_controller(evolved, tiny)
    from cnnum.robot.config import Simulation

    with pytest.raises(CompileError, match="gain -1.5"):
        compile_controller(ControllerFile(cpg_controller(swing_gain=-1.5), Simulation()),
                           "ideal")


def test_quantisation_report_lists_every_coefficient(evolved):
    ideal = compile_controller(evolved, "ideal")
    assert len(ideal.coefficients) == 38 and all(r["error"] == 0 for r in ideal.coefficients)
    c = compile_controller(evolved, "castle12")
    h = evolved.controller.dt(evolved.simulation.control_hz)
    step = 2.0 ** -9
    for r in c.coefficients:   # the image's 2^-9 codes, then the fold with h
        bound = (step / 2 + step / 2 / h) if r["name"] != "z" else (step / 2 + 2.0 ** -19 / h)
        assert abs(r["error"]) <= bound + 1e-12, r
    assert max(abs(r["error"]) for r in c.coefficients) > 1e-3
    text = c.report()
    assert "worst" in text and "chip time per tick" in text


def test_cli_errors_are_one_line_exit_2(tmp_path, capsys):
    src = str(data.path("sim", "evolved_v1.yaml"))
    rc = main(["compile", src, "--chip", "ace16k", "-o", str(tmp_path / "h.cnnasm")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.count("\n") == 0 and "--boundary zero-flux" in err
    assert not (tmp_path / "h.cnnasm").exists()
    rc = main(["compile", src, "--chip", "ace16k", "--boundary", "zero-flux", "-o",
               str(tmp_path / "h.cnnasm")])
    out = capsys.readouterr().out
    assert rc == 0 and out.count("warning: template") == 2 and "replaced by zero-flux" in out
