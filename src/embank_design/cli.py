"""The `embank-design` command line: thin commands that parse, call one library function, print.

Imports of heavy modules (numba, matplotlib, the solver) happen inside the commands so that
`embank-design size` starts fast.
"""

from __future__ import annotations

import sys
from typing import Annotated, Optional

import typer

from embank_design import __version__

# rich_markup_mode=None: help texts are plain text, so units such as [kJ] and [m/s] are printed
# as written instead of being read as rich markup tags (and dropped).
app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  context_settings={"help_option_names": ["-h", "--help"]},
                  help="Design of geogrid-reinforced rockfall protection embankments (2D DEM).")


def fail(message: str) -> "typer.Exit":
    """Print a one-line error and exit with code 2 (bad input)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=2)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"embank-design {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: Annotated[Optional[bool], typer.Option(
        "--version", callback=_version, is_eager=True, help="Print the version and exit.")] = None) -> None:
    """embank-design: size, simulate, calibrate and report rockfall protection embankments."""


# Commands are registered below, one block per area. Keep each block thin.
# --- dem: bench ---------------------------------------------------------------------------------
@app.command("bench")
def bench_command(
    disks: Annotated[str, typer.Option(help="Bed size: 4k, 16k, 64k (nx x 45 rows as LAMMPS), NXxNY or a disk count")] = "4k",
    steps: Annotated[int, typer.Option(min=1, help="Timed steps (dt = 2e-4 s)")] = 2000,
    seed: Annotated[int, typer.Option(help="Seed of the lattice jitter and radii")] = 4242,
    from_dump: Annotated[Optional[str], typer.Option(
        help="Start from this LAMMPS dump of a settled bed (in.dumpstate) instead of building one")] = None,
    check_steps: Annotated[str, typer.Option(
        help="Steps after which kinetic energy is reported, comma-separated ('' = no check)")] = "1,10,100,1000",
    settle_damped: Annotated[int, typer.Option(min=0, help="Damped settling steps (4e-4 s) of a built bed")] = 6000,
    settle_free: Annotated[int, typer.Option(min=0, help="Undamped settling steps (2e-4 s) of a built bed")] = 4000,
    dim: Annotated[int, typer.Option(min=2, max=3, help="2: the disk bed (run_bench.py); 3: the sphere bed (run_bench3d.py)")] = 2,
    spheres: Annotated[str, typer.Option(help="3D bed size: 8k, 16k, 32k, 128k or NXxNYxNZ")] = "8k",
    data: Annotated[Optional[str], typer.Option(
        help="3D: start from this LAMMPS .data twin of the settled bed (default: run_bench3d.py's, if there)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object")] = False,
) -> None:
    """Single-thread solver throughput on the LAMMPS anchor bed (particle-steps per second)."""
    import json

    if dim == 3:
        bench3d_command(spheres, steps, seed, data, check_steps, as_json)
        return
    from embank_design.dem.bench import bed_size, run_bench

    try:
        checks = tuple(int(v) for v in check_steps.split(",") if v.strip())
        if from_dump is None:
            bed_size(disks)
    except ValueError as exc:
        fail(str(exc) if "disks=" in str(exc) else f"check_steps={check_steps!r} is not a list of integers")
    if any(c < 1 for c in checks):
        fail(f"check_steps={check_steps!r}: steps must be >= 1")
    typer.echo(f"bench: {from_dump or disks + ' bed, seed ' + str(seed)}, {steps} timed steps of 2e-4 s, "
               f"single thread", err=as_json)
    try:
        res = run_bench(disks, steps, seed, from_dump, (settle_damped, settle_free), checks)
    except (OSError, ValueError) as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(res, indent=2))
        return
    typer.echo(f"N = {res['n_disks']} disks, {res['steps']} steps: loop {res['loop_time_s']:.3f} s, "
               f"setup {res['setup_time_s']:.2f} s, compile {res['compile_time_s']:.2f} s, "
               f"{res['neighbour_rebuilds']} neighbour rebuilds")
    for s, v in res.get("ke_check", {}).items():
        typer.echo(f"  KE after {s:>5s} steps: translation {v['ke_translation_J']:.6g} J/m, "
                   f"rotation {v['ke_rotation_J']:.6g} J/m")
    typer.echo(f"particle_steps_per_s={res['particle_steps_per_s']:.6g}")


def bench3d_command(spheres: str, steps: int, seed: int, data: str | None, check_steps: str,
                    as_json: bool) -> None:
    """`bench --dim 3`: the 3D bed of run_bench3d.py, with the KE match against LAMMPS."""
    import json

    from embank_design.dem3d.bench import bed_size, bench3d

    try:
        checks = tuple(int(v) for v in check_steps.split(",") if v.strip())
    except ValueError:
        fail(f"check_steps={check_steps!r} is not a list of integers")
    if any(c < 1 for c in checks):
        fail(f"check_steps={check_steps!r}: steps must be >= 1")
    try:
        bed_size(spheres)
    except ValueError as exc:
        fail(str(exc))
    typer.echo(f"bench --dim 3: {data or spheres + ' bed, seed ' + str(seed)}, {steps} timed steps "
               f"of 1e-4 s, single thread", err=as_json)
    try:
        res = bench3d(spheres, steps, seed, data, checks)
    except (OSError, ValueError) as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(res, indent=2))
        return
    typer.echo(f"N = {res['n_spheres']} spheres ({res['bed']}), {res['steps']} steps of "
               f"{res['dt_s']:g} s: loop {res['loop_time_s']:.3f} s, setup {res['setup_time_s']:.2f} s, "
               f"{res['neighbour_rebuilds']} neighbour rebuilds, "
               f"{res['contacts_per_sphere']:.2f} contacts per sphere")
    for row in res["ke_check"] or []:
        if "lammps_J" in row:
            typer.echo(f"  KE after {row['step']:>5d} steps: {row['ours_J']:.17g} J, LAMMPS "
                       f"{row['lammps_J']:.17g} J, relative difference {row['relative_difference']:.2g} "
                       f"(bound {row['tolerance']:g}): {'ok' if row['passed'] else 'FAILED'}")
        else:
            typer.echo(f"  KE after {row['step']:>5d} steps: {row['ours_J']:.17g} J (no LAMMPS reference)")
    typer.echo(f"particle_steps_per_s={res['particle_steps_per_s']:.6g}")


# --- impact: simulate ---------------------------------------------------------------------------
def parse_effects(values: list[str]) -> tuple:
    """'name=strength' options → ((name, strength), ...); exits 2 on a malformed one."""
    out = []
    for v in values or []:
        name, sep, val = v.partition("=")
        try:
            out.append((name.strip(), float(val)))
        except ValueError:
            fail(f"effect={v!r} is not NAME=STRENGTH with a numeric strength")
        if not sep:
            fail(f"effect={v!r} is not NAME=STRENGTH")
    from embank_design.config import SpecError
    from embank_design.gap.effects import effect

    for name, strength in out:   # an unknown effect or a strength out of range: exit 2 here, not mid-run
        try:
            effect(name).check(strength)
        except SpecError as e:
            fail(str(e))
    return tuple(out)


def parse_seeds(seeds: str, hint: str = "") -> tuple[int, ...]:
    """Packing seeds from "0,1,2"; exits 2 naming the option when a part is not an integer."""
    try:
        return tuple(int(x) for x in seeds.split(","))
    except ValueError:
        fail(f"seeds={seeds!r} is not a comma-separated list of integers{hint}")


def build_case(mass, velocity, energy, shape, impact_height, height, base_width, face_angle,
               unreinforced, resolution, effects, seed, max_time, impact_number=1, slice_model="B",
               slice_parameter=None, block_density=2650.0):
    """A CaseSpec from command options (energy in kJ); exits 2 naming a bad parameter."""
    from embank_design.config import BlockSpec, CaseSpec, EmbankmentSpec, GeometrySpec, SpecError
    from embank_design.units import kJ_to_J, mass_from_energy_kg, velocity_from_energy_m_s

    try:
        given = sum(v is not None for v in (mass, velocity, energy))
        if given != 2:
            raise SpecError("give exactly two of --mass [kg], --velocity [m/s], --energy [kJ]")
        if energy is not None and energy <= 0:
            raise SpecError(f"energy={energy:g} kJ is outside the valid range (0, inf) kJ")
        if mass is None:
            mass = mass_from_energy_kg(kJ_to_J(energy), velocity)
        if velocity is None:
            if mass <= 0:
                raise SpecError(f"mass={mass:g} kg is outside the valid range [50, 100000] kg")
            velocity = velocity_from_energy_m_s(kJ_to_J(energy), mass)
        geo = GeometrySpec(height_m=height, base_width_m=base_width, uphill_face_deg=face_angle,
                           downhill_face_deg=face_angle, n_layers=max(1, round(height / 0.6)))
        return CaseSpec(embankment=EmbankmentSpec(geometry=geo, reinforced=not unreinforced, resolution=resolution),
                        block=BlockSpec(mass_kg=mass, velocity_m_s=velocity, shape=shape,
                                        density_kg_m3=block_density),
                        impact_height_m=impact_height, seed=seed, effects=parse_effects(effects),
                        max_time_s=max_time, impact_number=impact_number, slice_model=slice_model,
                        slice_parameter=slice_parameter)
    except SpecError as e:
        fail(str(e))


def first_run_notes(case, mats) -> list[str]:
    """What a first `simulate` spends its minutes on (kernel compilation, the embankment's build),
    said before it starts, when the caches do not hold them yet."""
    from embank_design.dem.kernel_cache import cache_dir as kernel_cache
    from embank_design.embankment.cache import build_key, cache_dir as build_cache

    notes = []
    kdir = kernel_cache()
    if not any(kdir.glob("*.nbi")):
        notes.append(f"first run of this solver version: compiling the solver kernels (about a minute; "
                     f"once, cached in {kdir})")
    bpath = build_cache() / f"{build_key(case.embankment, case.seed, mats)}.npz"
    if not bpath.is_file():
        notes.append(f"building this embankment layer by layer as in the field (1-2 minutes at resolution "
                     f"'{case.embankment.resolution}'; once per geometry, resolution and seed, cached in "
                     f"{bpath.parent}, $EMBANK_CACHE_DIR)")
    return notes


@app.command("simulate")
def simulate_command(
    mass: Annotated[Optional[float], typer.Option(help="Block mass [kg]")] = None,
    velocity: Annotated[Optional[float], typer.Option(help="Block speed at impact [m/s]")] = None,
    energy: Annotated[Optional[float], typer.Option(help="Block kinetic energy [kJ] (with mass or velocity)")] = None,
    shape: Annotated[str, typer.Option(help="Block shape: cubic or spherical")] = "cubic",
    impact_height: Annotated[float, typer.Option(help="Block centre height above the base [m] (default 3.0, the Meano test's impact point; `size` assumes 2.0 m when no trajectory study is given)")] = 3.0,
    height: Annotated[float, typer.Option(help="Embankment height [m]")] = 4.2,
    base_width: Annotated[float, typer.Option(help="Embankment base width [m]")] = 5.0,
    face_angle: Annotated[float, typer.Option(help="Uphill and downhill face angle [deg] (default 67, the Meano test section's)")] = 67.0,
    unreinforced: Annotated[bool, typer.Option("--unreinforced", help="No geogrids")] = False,
    resolution: Annotated[str, typer.Option(help="Disk-size preset: tiny, campaign, paper")] = "campaign",
    effect: Annotated[Optional[list[str]], typer.Option(help="Unmodelled effect NAME=STRENGTH (repeatable)")] = None,
    seed: Annotated[int, typer.Option(help="Packing seed")] = 0,
    max_time: Annotated[float, typer.Option(help="Longest simulated impact time [s]")] = 5.0,  # config.DEFAULT_MAX_TIME_S
    slice_model: Annotated[str, typer.Option(help="How the 3D block loads the 2D slice: B equivalent block, "
                                                  "C side-shear slice, D spreading slice")] = "B",
    slice_parameter: Annotated[Optional[float], typer.Option(
        help="kappa for B [2, 20], psi for C [0.3, 3], spreading angle alpha_deg for D [5, 60] (default: the calibrated value)")] = None,
    block_density: Annotated[float, typer.Option(help="Block density [kg/m³] (the seed's Meano block: 3120)")] = 2650.0,
    model: Annotated[str, typer.Option(help="2d (the slice model, the default until the 3D segment is "
                                            "validated) or 3d (the segment with the real block)")] = "2d",
    half_length: Annotated[Optional[float], typer.Option(
        help="3D: half length of the segment L_half [m] (default 3.0)")] = None,
    out: Annotated[Optional[str], typer.Option(help="Folder for pictures and the snapshot")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the outputs as one JSON object")] = False,
) -> None:
    """Simulate one block impact on an embankment and print the measured outputs.

    The first run compiles the solver (about a minute) and builds the embankment (1-2 minutes at
    campaign resolution in 2D, longer in 3D); both are cached, so later runs of the same section
    skip the build."""
    if model not in ("2d", "3d"):
        fail(f"model={model!r} is not valid: choose 2d or 3d")
    if model == "2d" and half_length is not None:
        fail(f"half_length={half_length:g} m is a 3D option: give --model 3d")
    if model == "3d" and (slice_model != "B" or slice_parameter is not None):
        fail(f"slice_model={slice_model!r}, slice_parameter={slice_parameter!r}: the 3D model has no slice")
    case = build_case(mass, velocity, energy, shape, impact_height, height, base_width, face_angle,
                      unreinforced, resolution, effect, seed, max_time, slice_model=slice_model,
                      slice_parameter=slice_parameter, block_density=block_density)
    if out:
        from embank_design.files import check_out_dir

        try:
            check_out_dir(out)
        except ValueError as exc:
            fail(str(exc))
    if model == "3d":
        simulate3d(case, half_length, out, as_json)
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from embank_design.impact.runner import run_impact

    from embank_design.config import SLICE_MODELS
    from embank_design.embankment.materials import default_set
    from embank_design.impact.slice import slice_block

    err = Console(stderr=True)
    b = case.block
    mats, status = default_set()
    sb = slice_block(case, mats)
    err.print(f"block {b.mass_kg:.0f} kg {b.shape} at {b.velocity_m_s:.2f} m/s = {b.energy_J / 1e3:.0f} kJ, "
              f"impact at {case.impact_height_m:g} m (sp/h = {case.sp_over_h:.2f}), "
              f"{'reinforced' if case.embankment.reinforced else 'unreinforced'}, resolution {resolution}")
    err.print(f"slice model {case.slice_model} ({SLICE_MODELS[case.slice_model][0]} = "
              f"{sb.slice_parameter:.3g}): {sb.mass_per_m_kg:.0f} kg/m, size {sb.size_m:.2f} m, slice width "
              f"{sb.width_m:.2f} m; material set '{mats.name}': fill {status['fill']}; structure {status['structure']}")
    for note in first_run_notes(case, mats):
        err.print(note, markup=False)
    with Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(), console=err,
                  transient=True) as bar:
        task = bar.add_task("loading the solver kernels (compiling them on a first run)", total=1.0)
        run = run_impact(case, progress=lambda f, text: bar.update(task, completed=f, description=text),
                         pictures=bool(out))
    from embank_design.impact.pictures import penetration_note

    if out:
        from embank_design.impact.pictures import write_pictures

        for p in write_pictures(run, out):
            err.print(f"wrote {p}")
    err.print(penetration_note(run.outputs, run.history), markup=False)
    print_outputs({"model": "2d", **run.outputs}, as_json)


def print_outputs(outputs: dict, as_json: bool) -> None:
    """One JSON object on stdout, or a table of the outputs."""
    import json

    if as_json:
        typer.echo(json.dumps(outputs, default=float))
        return
    from rich.console import Console
    from rich.table import Table

    t = Table(title="Impact outputs (SI)")
    t.add_column("output")
    t.add_column("value", justify="right")
    for k, v in outputs.items():
        t.add_row(k, f"{v:.4g}" if isinstance(v, float) else str(v))
    Console().print(t)


def simulate3d(case, half_length: float | None, out: str | None, as_json: bool) -> None:
    """`simulate --model 3d`: the impact on the 3D segment (impact/runner3d.py)."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from embank_design.config import SpecError
    from embank_design.embankment.cache3d import cache_dir, segment_key
    from embank_design.embankment.materials3d import Fill3D, preset3d
    from embank_design.impact.runner3d import DEFAULT_HALF_LENGTH_M, run_impact3d

    err = Console(stderr=True)
    half = DEFAULT_HALF_LENGTH_M if half_length is None else half_length
    if case.effects:
        fail(f"effect={';'.join(f'{n}={v:g}' for n, v in case.effects)}: the effect library is not "
             "built for the 3D model yet; valid: none with --model 3d")
    try:
        res = preset3d(case.embankment.resolution)
    except (SpecError, ValueError, KeyError) as exc:
        fail(f"resolution={case.embankment.resolution!r}: {exc}")
    fill = Fill3D()
    b = case.block
    err.print(f"3D segment: block {b.mass_kg:.0f} kg {b.shape} ({b.size_m:.2f} m, {b.density_kg_m3:.0f} kg/m³) "
              f"at {b.velocity_m_s:.2f} m/s = {b.energy_J / 1e3:.0f} kJ, impact at {case.impact_height_m:g} m, "
              f"{'reinforced' if case.embankment.reinforced else 'unreinforced'}, resolution {res.name} "
              f"(spheres {res.r_min_m:g}-{res.r_max_m:g} m), half segment L_half = {half:g} m with a symmetry "
              f"plane through the block; fill {'calibrated' if fill.calibrated else 'from the 3D element fit (not yet validated)'}",
              markup=False)
    key = segment_key(case.embankment, case.seed, fill, res, half, case.embankment.reinforced)
    if not (cache_dir() / f"seg3d-{key}.npz").is_file():
        err.print(f"building this segment layer by layer (minutes to tens of minutes at '{res.name}'; once, "
                  f"cached in {cache_dir()})", markup=False)
    with Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(), console=err,
                  transient=True) as bar:
        task = bar.add_task("loading the 3D solver kernels (compiling them on a first run)", total=1.0)
        try:
            run = run_impact3d(case, half_length_m=half, fill=fill, pictures=bool(out),
                               progress=lambda f, text: bar.update(task, completed=f, description=text))
        except (SpecError, ValueError) as exc:
            fail(str(exc))
    o = run.outputs
    err.print(f"{o['n_particles']} particles, dt {o['dt_s']:.3g} s, {o['n_steps']} impact steps, impact "
              f"{o['impact_wall_time_s']:.1f} s wall (build {o['build_wall_time_s'] or 0:.0f} s, "
              f"{'cached' if o['build_cached'] else 'built now'})", markup=False)
    if out:
        from embank_design.impact.pictures3d import write_pictures3d

        for p in write_pictures3d(run, out):
            err.print(f"wrote {p}", markup=False)
    print_outputs(o, as_json)


# --- calibration: calibrate, validate -----------------------------------------------------------
calibrate_app = typer.Typer(invoke_without_command=True,
                            help="Calibration in two scales (DESIGN §4): `calibrate fill` on element tests, "
                                 "then `calibrate` for the slice model's structure parameter on MEANO-1.")
app.add_typer(calibrate_app, name="calibrate")


@calibrate_app.callback()
def calibrate_command(
    ctx: typer.Context,
    seeds: Annotated[str, typer.Option(help="Packing seeds, comma-separated")] = "0,1,2",
    resolution: Annotated[str, typer.Option(help="Disk-size preset: tiny, campaign, paper")] = "campaign",
    slice_models: Annotated[str, typer.Option(help="Slice models to fit, comma-separated (B, C)")] = "B,C",
    max_evals: Annotated[int, typer.Option(min=2, max=40, help="Evaluations per slice model")] = 6,
    workers: Annotated[int, typer.Option(min=1, max=64, help="Parallel processes")] = 2,
    data_dir: Annotated[Optional[str], typer.Option(help="Data folder (default: the repository's data/)")] = None,
    package_copy: Annotated[bool, typer.Option(help="Also make it the packaged default set")] = True,
) -> None:
    """Fit each slice model's structure parameter to the Meano test (MEANO-1); fill untouched."""
    if ctx.invoked_subcommand is not None:
        return
    from embank_design.config import RESOLUTIONS, SLICE_MODELS

    if resolution not in RESOLUTIONS:
        fail(f"resolution={resolution!r} is not one of {', '.join(RESOLUTIONS)}")
    seed_list = parse_seeds(seeds)
    models = tuple(m.strip() for m in slice_models.split(",") if m.strip())
    for m in models:
        if m not in SLICE_MODELS:
            fail(f"slice_models={slice_models!r}: {m!r} is not one of {', '.join(SLICE_MODELS)}")
    from embank_design.calibration.calibrate import calibrate, write_calibration
    from embank_design.campaign.paths import data_dir as resolve_data

    rec = calibrate(seed_list, resolution, models, max_evals=max_evals, workers=workers,
                    log=lambda m: typer.echo(m, err=True))
    for p in write_calibration(rec, resolve_data(data_dir), package_copy):
        typer.echo(f"wrote {p}")
    for name, fit in rec["slice_models"].items():
        typer.echo(f"slice model {name}: {fit['parameter_name']} = {fit['parameter']:.3g} -> {fit['status']}")


@calibrate_app.command("fill")
def calibrate_fill_command(
    resolution: Annotated[str, typer.Option(help="Disk-size preset of the samples: tiny, campaign, paper")] = "campaign",
    seed: Annotated[int, typer.Option(help="Packing seed of the samples")] = 0,
    data_dir: Annotated[Optional[str], typer.Option(help="Data folder (default: the repository's data/)")] = None,
    package_copy: Annotated[bool, typer.Option(help="Also make it the packaged fill set")] = True,
    width: Annotated[float, typer.Option(min=0.1, max=20.0, help="Biaxial sample width [m]")] = 2.0,
    height: Annotated[float, typer.Option(min=0.1, max=40.0, help="Biaxial sample height [m]")] = 4.0,
    fit: Annotated[bool, typer.Option(help="Fit the micro-parameters (else: run the tests on the start set)")] = True,
    model: Annotated[str, typer.Option(help="2d: biaxial tests of the disk fill; 3d: triaxial tests of the sphere fill")] = "2d",
    rounds: Annotated[int, typer.Option(min=1, max=20, help="3d: most fitting rounds (3 triaxial tests each)")] = 4,
) -> None:
    """Fit the fill micro-parameters on element tests: biaxial at 20/50/100 kPa, direct shear on a
    geogrid chain, chain tension (2d); triaxial at 20/50/100 kPa (3d)."""
    from embank_design.config import RESOLUTIONS

    if model not in ("2d", "3d"):
        fail(f"model={model!r} is not one of 2d, 3d")
    if model == "3d":
        calibrate_fill3d(resolution, seed, data_dir, width, rounds, fit)
        return

    if resolution not in RESOLUTIONS:
        fail(f"resolution={resolution!r} is not one of {', '.join(RESOLUTIONS)}")
    from embank_design.calibration.element import calibrate_fill
    from embank_design.campaign.paths import data_dir as resolve_data

    typer.echo(f"calibrate fill: resolution {resolution}, seed {seed}, sample {width:g} × {height:g} m, "
               f"fit {'on' if fit else 'off'}", err=True)
    for p in calibrate_fill(resolution, seed, resolve_data(data_dir), package_copy,
                            log=lambda m: typer.echo(m, err=True), width_m=width, height_m=height, fit=fit):
        typer.echo(f"wrote {p}")


def calibrate_fill3d(resolution: str, seed: int, data_dir: str | None, width: float, rounds: int,
                     fit: bool) -> None:
    """`calibrate fill --model 3d`: the triaxial fit, written to data/calibration/element3d/."""
    from embank_design.calibration.element3d_fit import fit_fill3d, write_record
    from embank_design.campaign.paths import data_dir as resolve_data
    from embank_design.embankment.materials3d import PRESETS_3D, preset3d

    if resolution not in PRESETS_3D:
        fail(f"resolution={resolution!r} is not one of {', '.join(sorted(PRESETS_3D))} (3d presets)")
    res = preset3d(resolution)
    if width < 8 * res.r_max_m:
        fail(f"width={width:g} m: at least {8 * res.r_max_m:g} m (8 sphere diameters) for resolution {resolution}")
    out = resolve_data(data_dir) / "calibration" / "element3d"
    typer.echo(f"calibrate fill --model 3d: resolution {resolution}, seed {seed}, sample {width:g} × "
               f"{2 * width:g} × {width:g} m, {'up to ' + str(rounds) + ' rounds' if fit else 'the start set only'}",
               err=True)
    fill, history = fit_fill3d(res, width, seed, rounds if fit else 1, log=lambda m: typer.echo(m, err=True))
    for p in write_record(history, res, width, seed, out):
        typer.echo(f"wrote {p}")


@calibrate_app.command("diagnose")
def calibrate_diagnose_command(
    slice_model: Annotated[str, typer.Option(help="Slice model: B or C")] = "B",
    parameter: Annotated[Optional[float], typer.Option(help="kappa (B) or psi (C); default: the prior")] = None,
    resolution: Annotated[str, typer.Option(help="Disk-size preset")] = "campaign",
    seed: Annotated[int, typer.Option(help="Packing seed")] = 0,
    out: Annotated[str, typer.Option(help="Output folder")] = "data/calibration/diagnosis",
) -> None:
    """Where the energy of the MEANO-1 impact goes and what breaks first (regional ledger, snapshots)."""
    from embank_design.config import RESOLUTIONS, SLICE_MODELS, SpecError, check_slice

    if resolution not in RESOLUTIONS:
        fail(f"resolution={resolution!r} is not one of {', '.join(RESOLUTIONS)}")
    try:
        check_slice(slice_model, parameter)
    except SpecError as e:
        fail(str(e))
    from pathlib import Path

    from embank_design.calibration.diagnosis import diagnose_case

    p = parameter if parameter is not None else SLICE_MODELS[slice_model][2]
    for path in diagnose_case(slice_model, p, Path(out), resolution, seed, log=lambda m: typer.echo(m, err=True)):
        typer.echo(f"wrote {path}")


@app.command("validate")
def validate_command(
    resolution: Annotated[str, typer.Option(help="Disk-size preset of the validation runs")] = "campaign",
    coarse: Annotated[str, typer.Option(help="Coarser preset for the discretisation finding (e)")] = "tiny",
    slice_models: Annotated[str, typer.Option(help="Slice models to validate side by side, comma-separated")] = "B,C",
    seed: Annotated[int, typer.Option(help="Packing seed")] = 0,
    workers: Annotated[int, typer.Option(min=1, max=64, help="Parallel processes")] = 2,
    data_dir: Annotated[Optional[str], typer.Option(help="Data folder (default: the repository's data/)")] = None,
    model: Annotated[str, typer.Option(help="2d (the slice models) or 3d (the segment, nothing fitted)")] = "2d",
    seeds: Annotated[str, typer.Option(help="3D: packing seeds of MEANO-1, comma-separated")] = "0,1,2",
    half_length: Annotated[Optional[float], typer.Option(help="3D: segment half length L_half [m] (default 3.0)")] = None,
    only: Annotated[Optional[str], typer.Option(
        help="3D: run only the cases whose key starts with one of these (comma-separated, e.g. MEANO-1); "
             "the report is written once every case has run")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON")] = False,
) -> None:
    """Validate the calibrated model (nothing fitted): MEANO-2, MEANO-U1, the seed's Table 2 and
    findings, plausibility; both slice models side by side, the better one is the default. With
    --model 3d: the 3D segment, MEANO-1 on several seeds first, 2D beside it."""
    import json

    from embank_design.config import RESOLUTIONS, SLICE_MODELS

    if model not in ("2d", "3d"):
        fail(f"model={model!r} is not valid: choose 2d or 3d")
    if model == "3d":
        validate3d_command(resolution, seeds, half_length, only, data_dir, as_json)
        return

    for name, val in (("resolution", resolution), ("coarse", coarse)):
        if val not in RESOLUTIONS:
            fail(f"{name}={val!r} is not one of {', '.join(RESOLUTIONS)}")
    models = tuple(m.strip() for m in slice_models.split(",") if m.strip())
    for m in models:
        if m not in SLICE_MODELS:
            fail(f"slice_models={slice_models!r}: {m!r} is not one of {', '.join(SLICE_MODELS)}")
    from rich.console import Console

    from embank_design.calibration.report import print_validation
    from embank_design.calibration.validate import validate, write_validation
    from embank_design.campaign.paths import data_dir as resolve_data

    err = Console(stderr=True)
    rep = validate(resolution, seed, models, coarse,
                   progress=lambda n, k, key: err.print(f"[{n + 1}/{k}] {key}"), workers=workers,
                   data_dir=data_dir)
    paths = write_validation(rep, resolve_data(data_dir))
    if as_json:
        typer.echo(json.dumps(rep, default=float))
    else:
        print_validation(rep, Console())
        for p in paths:
            err.print(f"wrote {p}")


def validate3d_command(resolution: str, seeds: str, half_length: float | None, only: str | None,
                       data_dir: str | None, as_json: bool) -> None:
    """`validate --model 3d` (calibration/validate3d.py)."""
    import json

    from rich.console import Console

    from embank_design.calibration.validate3d import validate3d, write_report
    from embank_design.campaign.paths import data_dir as resolve_data
    from embank_design.embankment.materials3d import PRESETS_3D

    if resolution not in PRESETS_3D:
        fail(f"resolution={resolution!r} is not one of {', '.join(PRESETS_3D)} (3D presets)")
    seed_list = parse_seeds(seeds)
    if min(seed_list) < 0:
        fail(f"seeds={seeds!r}: seeds must be >= 0")
    if half_length is not None and not 0.5 <= half_length <= 20.0:
        fail(f"half_length={half_length:g} m is outside the valid range [0.5, 20] m")
    err = Console(stderr=True)
    out = validate3d(resolve_data(data_dir), resolution, seed_list, half_length,
                     tuple(o.strip() for o in (only or "").split(",") if o.strip()),
                     progress=lambda n, k, key: err.print(f"[{n + 1}/{k}] {key}", markup=False))
    rep = out["report"]
    if rep is not None:
        path = write_report(rep, resolve_data(data_dir))
        err.print(f"wrote {path}", markup=False)
    else:
        err.print(f"not every case has run: missing {', '.join(out['missing'])}; the report is written once "
                  "they have (rerun without --only)", markup=False)
    doc = rep if rep is not None else {"missing": out["missing"], "results": out["results"], "model": "3d"}
    if as_json:
        typer.echo(json.dumps(doc, default=float))
    else:
        for key, o in out["results"].items():
            err.print(f"{key}: footprint {o['uphill_penetration_m']:.3f} m, bulging {o['downhill_displacement_m']:.3f} m, "
                      f"stopped {o['block_stopped']}, collapsed {o['collapsed']}, duration {o['impact_duration_s'] * 1e3:.0f} ms",
                      markup=False)


# --- campaign: campaign run/status, fit ----------------------------------------------------------
campaign_app = typer.Typer(no_args_is_help=True,
                           help="DEM campaigns: run a grid of impact cases, see what is done.")
app.add_typer(campaign_app, name="campaign")

_CAMPAIGN_NAME = Annotated[str, typer.Argument(
    help="Campaign name (data/campaigns/NAME.toml) or path to a .toml spec")]
_DATA_DIR = Annotated[Optional[str], typer.Option(
    help="Data directory holding campaigns/ (default: $EMBANK_DATA_DIR, else the repository's data/)")]


def _campaign_open(name: str, data_dir: Optional[str]):
    """(Campaign, ResultStore) of a campaign name or spec path; bad input exits with code 2."""
    from embank_design.campaign import paths
    from embank_design.campaign.grid import GridError, load_campaign
    from embank_design.campaign.store import ResultStore

    try:
        cname, spec, csv_path = paths.resolve(name, data_dir)
        return load_campaign(spec, cname), ResultStore(csv_path)
    except (FileNotFoundError, GridError) as exc:
        fail(str(exc))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        fail(f"campaign={name!r} is not a readable campaign spec (TOML, e.g. data/campaigns/tiny.toml): "
             f"{type(exc).__name__}: {str(exc).splitlines()[0][:120]}")


@campaign_app.command("run")
def campaign_run(
    name: _CAMPAIGN_NAME = "default",
    workers: Annotated[Optional[int], typer.Option(
        help="Local worker processes, one case each (default: CPU count; 0 = in this process)")] = None,
    scheduler: Annotated[Optional[str], typer.Option(
        help="Dask scheduler address, e.g. tcp://host:8786, instead of the local pool")] = None,
    limit: Annotated[Optional[int], typer.Option(help="Run at most K of the missing cases")] = None,
    data_dir: _DATA_DIR = None,
    case_function: Annotated[Optional[str], typer.Option(
        hidden=True, help="module:function to run instead of impact.runner.run_case")] = None,
) -> None:
    """Run the missing cases of a campaign; each row is written to NAME.csv as its case ends."""
    import os

    from embank_design.campaign.runners import load_case_function, run_campaign

    if workers is not None and workers < 0:
        fail(f"workers={workers} is outside the valid range [0, inf)")
    if limit is not None and limit < 0:
        fail(f"limit={limit} is outside the valid range [0, inf)")
    if scheduler is not None and "://" not in scheduler:
        fail(f"scheduler={scheduler!r} is not an address like tcp://host:8786")
    camp, store = _campaign_open(name, data_dir)
    fn = None
    if case_function:
        try:
            fn = load_case_function(case_function)
        except ValueError as exc:
            fail(str(exc))
    where = (f"Dask scheduler {scheduler}" if scheduler else
             "this process" if workers == 0 else f"{workers or os.cpu_count()} local workers")
    typer.echo(f"campaign {camp.name}: {len(camp.cases)} cases, {len(camp.skipped)} skipped as "
               f"implausible; running on {where} -> {store.path}")
    import resource
    import time

    t0 = time.perf_counter()
    try:
        report = run_campaign(camp, store, fn, workers, scheduler, limit, show_progress=True)
    except OSError as exc:
        if scheduler:
            fail(f"scheduler={scheduler!r}: cannot use the Dask cluster ({exc})")
        raise
    typer.echo(f"ran {len(report.ran)}, failed {len(report.failed)}, already done {report.resumed}"
               + (f", {report.pending_left} left by --limit" if report.pending_left else "")
               + (f"; {report.stale} of the cases run replaced stale rows (another model)"
                  if report.stale else ""))
    cpu = sum(getattr(resource.getrusage(w), a) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
              for a in ("ru_utime", "ru_stime"))
    typer.echo(f"wall {(time.perf_counter() - t0) / 60:.1f} min, CPU {cpu / 60:.1f} min"
               + ("" if scheduler is None else " (this machine only; the cluster's CPU is not counted)"))
    if report.ran:
        from embank_design.campaign.timing import case_wall_times, timing_line

        ran = set(report.ran)
        typer.echo(timing_line(case_wall_times(r for r in store.rows().values() if r["case_id"] in ran),
                               "cases run"))
    for cid, err in report.failed:
        typer.echo(f"failed: {cid}: {err}", err=True)
    if report.failed:
        raise typer.Exit(code=1)


@campaign_app.command("status")
def campaign_status_command(
    name: _CAMPAIGN_NAME = "default",
    data_dir: _DATA_DIR = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object")] = False,
) -> None:
    """What a campaign has done: cases done, missing (with their last error), stale rows (of
    another model), skipped."""
    import json

    from embank_design.campaign.status import campaign_status, status_dict, status_lines
    from embank_design.campaign.store import StoreError

    camp, store = _campaign_open(name, data_dir)
    try:
        st = campaign_status(camp, store)
    except StoreError as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(status_dict(st), indent=2))
    else:
        typer.echo("\n".join(status_lines(st)))


@campaign_app.command("prune")
def campaign_prune_command(
    name: _CAMPAIGN_NAME = "default",
    ended_by: Annotated[Optional[str], typer.Option(
        help="Also delete the current rows that ended this way (one of rest, clear, escape, rupture, "
             "max_time), to run them again after a change of how runs end")] = None,
    data_dir: _DATA_DIR = None,
) -> None:
    """Delete the stale rows of a campaign (computed with another model than the current one),
    so that the CSV holds one model's design basis."""
    from embank_design.campaign.status import campaign_status
    from embank_design.campaign.store import StoreError
    from embank_design.impact.runner import ENDED_BY

    if ended_by is not None and ended_by not in ENDED_BY:
        fail(f"ended_by={ended_by!r} is not one of {', '.join(ENDED_BY)}")
    camp, store = _campaign_open(name, data_dir)
    try:
        st = campaign_status(camp, store)
        stale = set(st.stale)
        ended = [r["case_id"] for r in store.rows().values()
                 if ended_by is not None and r.get("ended_by") == ended_by and r["case_id"] not in stale]
        n = store.prune(list(st.stale) + ended)
    except StoreError as exc:
        fail(str(exc))
    typer.echo(f"campaign {camp.name}: deleted {n} rows: {len(st.stale)} stale (another model than "
               f"{', '.join(st.model_hashes)})" + (f", {len(ended)} that ended by {ended_by}" if ended_by else "")
               + f" ({store.path})")


# --- design: size --------------------------------------------------------------------------------
@app.command("size")
def size_command(
    energy: Annotated[float, typer.Option(help="Characteristic block energy E_k [kJ].")],
    mass: Annotated[Optional[float], typer.Option(help="Block mass [kg] (default: every block of the design basis that reaches this energy at a speed it ran; the governing one is named).")] = None,
    velocity: Annotated[Optional[float], typer.Option(help="Block speed at impact [m/s].")] = None,
    shape: Annotated[Optional[str], typer.Option(help="Block shape: cubic | spherical (default: every shape the design basis can size).")] = None,
    impact_height: Annotated[Optional[float], typer.Option(help="Passing height above the base from a trajectory study [m] (default 2.0, the Japanese Rockfall Countermeasure Handbook value when no trajectory study is given; `simulate` defaults to 3.0, the Meano test's impact point).")] = None,
    freeboard: Annotated[Optional[float], typer.Option(help="Freeboard above the impact point [m] (default max(0.5, block radius)).")] = None,
    face_angle: Annotated[Optional[float], typer.Option(help="Both face angles from the horizontal [deg] (sizing default: searches the design basis angles, 60-70; a checked section defaults to 67, the Meano test section's, as in `simulate`).")] = None,
    unreinforced: Annotated[bool, typer.Option("--unreinforced", help="Compacted soil without geogrids.")] = False,
    survey: Annotated[str, typer.Option(help="Topographic survey quality high|low (gamma_Dp 1.02|1.10).")] = "high",
    block_precision: Annotated[str, typer.Option(help="Design-block volume precision high|low (gamma_vol 1.02|1.10).")] = "high",
    trajectory: Annotated[str, typer.Option(help="Trajectory restitution coefficients back-analysis|literature (gamma_Tr 1.02|1.10).")] = "literature",
    gamma_unit_weight: Annotated[float, typer.Option(help="Factor on rock unit weight gamma_gamma [-].")] = 1.0,
    gamma_r: Annotated[float, typer.Option("--gamma-r", help="Resistance factor on E_crit [-].")] = 1.2,
    limit_downhill: Annotated[float, typer.Option(help="Serviceability limit of downhill displacement [m].")] = 0.30,
    limit_ultimate: Annotated[float, typer.Option(help="Ultimate limit of downhill displacement [m].")] = 0.50,
    penetration_fraction: Annotated[float, typer.Option(help="Allowed uphill penetration as a fraction of sp [-].")] = 0.5,
    laws: Annotated[Optional[str], typer.Option(help="Design basis file (default: the one shipped in the package).")] = None,
    check_height: Annotated[Optional[float], typer.Option(help="Check this section instead of sizing one: its height [m] (with --check-base-width).")] = None,
    check_base_width: Annotated[Optional[float], typer.Option(help="... and its base width [m]; faces from --face-angle (default 67).")] = None,
    json_out: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
) -> None:
    """Preliminary sizing for a design block energy, from the DEM design basis (laws.json); with
    --check-height and --check-base-width, the checks of that section instead.

    Exit code: 0 when the section passes every check, 1 when a check fails (or no section
    passes), 2 on bad input."""
    import json

    from embank_design.config import SpecError
    from embank_design.design.basis import BasisMissing, load_laws
    from embank_design.design.factors import PartialFactors
    from embank_design.design.sizing import SizingInput, layered_section, size_embankment

    try:
        section = None
        if (check_height is None) != (check_base_width is None):
            raise SpecError("check_height and check_base_width go together: give both to check a section")
        if check_height is not None:
            a = 67.0 if face_angle is None else face_angle
            section = layered_section(check_height, check_base_width, a, a)
        inp = SizingInput(
            section=section,
            energy_J=energy * 1e3, mass_kg=mass, velocity_m_s=velocity, shape=shape,
            reinforced=not unreinforced, impact_height_m=impact_height, freeboard_m=freeboard,
            face_angle_deg=face_angle,
            factors=PartialFactors(survey, block_precision, trajectory, gamma_unit_weight, gamma_r),
            penetration_fraction=penetration_fraction, limit_downhill_sls_m=limit_downhill,
            limit_downhill_uls_m=limit_ultimate)
        result = size_embankment(inp, load_laws(laws))
    except (SpecError, BasisMissing) as exc:
        fail(str(exc))
    if json_out:
        typer.echo(json.dumps(result))
    else:
        from embank_design.design.render import render_sizing

        render_sizing(result)
    if not (result["passed"] and result["feasible"]):
        raise typer.Exit(code=1)


@app.command("fit")
def fit_command(
    name: Annotated[str, typer.Argument(help="Campaign name: reads data/campaigns/NAME.csv.")] = "default",
    data_dir: Annotated[str, typer.Option(help="Data directory holding campaigns/ and calibration/.")] = "data",
    package_copy: Annotated[bool, typer.Option(help="Also write the packaged basis src/embank_design/basis/laws.json.")] = True,
    refine_budget: Annotated[int, typer.Option(min=0, help="Extra DEM runs for the E_crit bisection before fitting (0 = none).")] = 0,
    workers: Annotated[Optional[int], typer.Option(help="Local worker processes for the refinement runs.")] = None,
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler ADDRESS for the refinement runs.")] = None,
) -> None:
    """Fit the design laws (group lines, pooled models, critical energies) → data/laws.json."""
    from embank_design.design.fit import fit_campaign

    try:
        laws, written = fit_campaign(name, data_dir, package_copy, refine_budget, workers, scheduler)
    except (FileNotFoundError, ValueError) as exc:
        fail(str(exc))
    if "refinement" in laws["critical"]:
        ref = laws["critical"]["refinement"]
        typer.echo(f"E_crit refinement: {ref['runs']} extra runs of a budget of {ref['budget']}; "
                   f"{'all brackets within tolerance' if ref['converged'] else 'brackets still open'}")
    pending = len(laws["critical"]["pending_refinement"])
    stale = laws["campaign"].get("n_rows_stale", 0)
    typer.echo(f"fitted campaign {name!r} ({laws['campaign']['n_rows_used']} rows used of "
               f"{laws['campaign']['n_rows']} of the current model"
               + (f", {stale} stale rows of another model left out" if stale else "")
               + f", sha256 {laws['campaign']['sha256']}); "
               f"{len(laws['groups'])} groups; {pending} critical-energy brackets still wider than "
               f"{laws['critical']['rel_tol']:.0%}")
    for g in laws["groups"]:
        r2 = {o.split("_")[0]: f"{ln['r2']:.2f} (n {ln['n']})" for o, ln in g["lines"].items() if ln}
        if r2:
            typer.echo(f"  {g['shape']} {g['mass_kg'] / 1e3:g} t, sp/h {g['sp_over_h']:.2f}"
                       f"{'' if g['reinforced'] else ', unreinforced'}: R² "
                       + ", ".join(f"{k} {v}" for k, v in r2.items()))
    for f in laws.get("findings", []):
        typer.echo(f"  seed finding {f['name']}: {'holds' if f['holds'] else 'does NOT hold'} ({f['text']})")
    for p in written:
        typer.echo(f"wrote {p}")


# --- charts and report ---------------------------------------------------------------------------
@app.command("charts")
def charts_command(
    out: Annotated[str, typer.Option(help="Directory for the charts (PNG, SVG and the numbers beside each).")] = "charts",
    data_dir: Annotated[Optional[str], typer.Option(help="Design-basis directory (campaigns/, laws.json, validation/, snapshots/; default: the repository's data/, else the copy shipped in the package).")] = None,
) -> None:
    """Regenerate the design charts from the design basis alone (no DEM run)."""
    from embank_design.files import check_out_dir
    from embank_design.plots.charts import make_charts
    from embank_design.plots.inputs import MissingInput, resolve_data_dir

    try:
        data = resolve_data_dir(data_dir)
        check_out_dir(out)
    except (MissingInput, ValueError) as exc:
        fail(str(exc))
    typer.echo(f"charts from {data}/ into {out}/")
    for oc in make_charts(data, out):
        if oc.skipped:
            typer.echo(f"  skipped {oc.name}: missing input: {oc.skipped}")
        else:
            typer.echo(f"  wrote {oc.name}: " + ", ".join(p.name for p in oc.paths))
        for note in oc.notes:
            typer.echo(f"    note: {note}")


@app.command("report")
def report_command(
    out: Annotated[str, typer.Option(help="Output directory for report.html / report.pdf.")],
    energy: Annotated[Optional[float], typer.Option(help="Characteristic block energy E_k [kJ] (else energy_kJ of the site file).")] = None,
    site: Annotated[Optional[str], typer.Option(help="Site file (TOML): project, design block, factors (e.g. data/sites/example.toml).")] = None,
    format: Annotated[str, typer.Option("--format", help="html | pdf | both.")] = "html",
    mass: Annotated[Optional[float], typer.Option(help="Block mass [kg].")] = None,
    velocity: Annotated[Optional[float], typer.Option(help="Block speed at impact [m/s].")] = None,
    shape: Annotated[Optional[str], typer.Option(help="Block shape: cubic | spherical.")] = None,
    impact_height: Annotated[Optional[float], typer.Option(help="Passing height above the base from a trajectory study [m].")] = None,
    data_dir: Annotated[Optional[str], typer.Option(help="Design-basis directory (default: the repository's data/, else the copy shipped in the package).")] = None,
) -> None:
    """A design report a road/rail authority can read: HTML (one offline file) and/or PDF."""
    from embank_design.config import SpecError
    from embank_design.plots.inputs import MissingInput
    from embank_design.report.build import FORMATS, make_report
    from embank_design.report.render import PdfEngineMissing

    if format not in FORMATS:
        fail(f"format={format!r} is not one of {', '.join(FORMATS)}")
    if energy is not None and not 0.0 < energy <= 1.0e5:
        fail(f"energy={energy:g} kJ is outside the valid range (0, 100000] kJ")
    def announce(data):
        typer.echo(f"report for E_k = {energy if energy is not None else 'site file'} kJ, site {site or '(none)'}, "
                   f"format {format}, design basis {data}, into {out}/")

    try:
        paths = make_report(energy, out, format, site, data_dir, mass, velocity, shape, impact_height,
                            announce=announce)
    except (SpecError, MissingInput, PdfEngineMissing) as exc:
        fail(str(exc))
    for p in paths:
        typer.echo(f"  wrote {p}")


# --- gap: gap diagnose/check ---------------------------------------------------------------------
gap_app = typer.Typer(no_args_is_help=True,
                      help="Sim-to-real gap: where it lies, which effect explains it, how far it shrinks.")
app.add_typer(gap_app, name="gap")
_GAP_SURROGATE = Annotated[Optional[str], typer.Option(
    help="Effect campaign the surrogate is fitted from (data/campaigns/NAME.csv; default: effects if run, else effects_tiny)")]


@gap_app.command("diagnose")
def gap_diagnose_command(
    observed: Annotated[str, typer.Option(help="Observation CSV (schema of shared/data/README.md)")],
    kind: Annotated[str, typer.Option(help="Rows used: all, measured or simulated_peer")] = "all",
    fast: Annotated[bool, typer.Option("--fast", help="Surrogate screen instead of the paired DEM design (seconds; its noise, the surrogate's cross-validated error, is about twice the DEM's seed scatter)")] = False,
    model: Annotated[str, typer.Option(help="Simulator of the paired design: 2d or 3d")] = "2d",
    resolution: Annotated[str, typer.Option(help="Disk-size preset of the paired design: tiny, campaign, paper")] = "campaign",
    seeds: Annotated[str, typer.Option(help="Packing seeds of the paired design, comma-separated (at least 3)")] = "0,1,2",
    scheduler: Annotated[Optional[str], typer.Option(help="Dask scheduler address for the paired design's runs (default: local pool)")] = None,
    surrogate: _GAP_SURROGATE = None,
    resim: Annotated[int, typer.Option(help="--fast: held-out cases re-simulated with the DEM before/after the best effect (0 = surrogate only)")] = 0,
    workers: Annotated[int, typer.Option(help="Local worker processes for the DEM runs")] = 1,
    name: Annotated[Optional[str], typer.Option(help="Result name: data/gap/NAME.json (default: file stem and kind)")] = None,
    out: Annotated[Optional[str], typer.Option(help="Folder for the JSON and the charts")] = None,
    data_dir: Annotated[Optional[str], typer.Option(help="Data directory (campaigns/, gap/)")] = None,
    save: Annotated[bool, typer.Option(help="Also write data/gap/NAME.json (read by the report)")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object")] = False,
) -> None:
    """Diagnose the gap between the simulator and observed impacts (paired DEM design by default)."""
    import json

    from embank_design.config import RESOLUTIONS, SpecError
    from embank_design.gap.api import KINDS, print_diagnosis, run_diagnose

    if kind not in KINDS:
        fail(f"kind={kind!r} is not one of {', '.join(KINDS)}")
    if model not in ("2d", "3d"):
        fail(f"model={model!r} is not one of 2d, 3d")
    if resolution not in RESOLUTIONS:
        fail(f"resolution={resolution!r} is not one of {', '.join(RESOLUTIONS)}")
    from embank_design.gap.paired import MIN_SEEDS

    seed_list = parse_seeds(seeds, f" (at least {MIN_SEEDS}, e.g. 0,1,2)")
    if len(set(seed_list)) < MIN_SEEDS or min(seed_list) < 0:
        fail(f"seeds={seeds!r}: the paired design needs at least {MIN_SEEDS} distinct packing seeds >= 0")
    if not 0 <= resim <= 50:
        fail(f"resim={resim} is outside the valid range [0, 50]")
    if workers < 1:
        fail(f"workers={workers} is outside the valid range [1, inf)")
    how = (f"surrogate {surrogate or 'default'} (--fast), {resim} DEM re-simulations" if fast else
           f"paired DEM design ({model}, resolution {resolution}, seeds {seeds}, "
           f"{'scheduler ' + scheduler if scheduler else f'{workers} local worker(s)'})")
    typer.echo(f"gap diagnose: {observed} ({kind} rows), {how}", err=True)
    try:
        result, written = run_diagnose(observed, kind, surrogate, data_dir, resim, workers, out, name,
                                       write_data=save, fast=fast, model=model, resolution=resolution,
                                       seeds=seed_list, scheduler=scheduler,
                                       announce=lambda line: typer.echo(line, err=True))
    except (FileNotFoundError, SpecError, ValueError) as exc:
        fail(str(exc))
    for p in written:
        typer.echo(f"wrote {p}", err=True)
    if as_json:
        typer.echo(json.dumps(result))
    else:
        print_diagnosis(result)


@gap_app.command("check")
def gap_check_command(
    trials: Annotated[int, typer.Option(help="Blind trials")] = 12,
    seed: Annotated[int, typer.Option(help="Seed of the hidden truths")] = 0,
    simulator: Annotated[str, typer.Option(help="Pseudo-observations from: surrogate (short form) or dem (fresh DEM runs, diagnosed on the paired design)")] = "surrogate",
    surrogate: _GAP_SURROGATE = None,
    model: Annotated[str, typer.Option(help="dem: simulator of the paired design and the trials, 2d or 3d")] = "2d",
    resolution: Annotated[str, typer.Option(help="dem: disk-size preset of the paired design and the trials")] = "campaign",
    rows: Annotated[int, typer.Option(help="dem: observations a trial draws from the fixed pool of 6 conditions")] = 5,
    design_seeds: Annotated[str, typer.Option(help="dem: packing seeds of the paired design, comma-separated (at least 3; not the trials' 3, 4)")] = "0,1,2",
    scheduler: Annotated[Optional[str], typer.Option(help="dem: Dask scheduler address (default: local pool)")] = None,
    workers: Annotated[int, typer.Option(help="Local worker processes for the DEM runs")] = 1,
    impacts: Annotated[str, typer.Option(help="surrogate: impacts per trial, LO-HI (inclusive)")] = "10-30",
    out: Annotated[Optional[str], typer.Option(help="Result JSON (default data/gap/check/check_SIMULATOR_....json)")] = None,
    data_dir: Annotated[Optional[str], typer.Option(help="Data directory (campaigns/, gap/)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object")] = False,
) -> None:
    """Blind check: hidden effects, pseudo-observations, diagnosis without the label."""
    import json

    from embank_design.config import RESOLUTIONS, SpecError
    from embank_design.gap.api import check_lines, run_blind_check

    if not 1 <= trials <= 1000:
        fail(f"trials={trials} is outside the valid range [1, 1000]")
    if simulator not in ("surrogate", "dem"):
        fail(f"simulator={simulator!r} is not one of surrogate, dem")
    if model not in ("2d", "3d"):
        fail(f"model={model!r} is not one of 2d, 3d")
    if resolution not in RESOLUTIONS:
        fail(f"resolution={resolution!r} is not one of {', '.join(RESOLUTIONS)}")
    if not 3 <= rows <= 6:
        fail(f"rows={rows} is outside the valid range [3, 6]")
    if workers < 1:
        fail(f"workers={workers} is outside the valid range [1, inf)")
    from embank_design.gap.paired import check_design_seeds

    try:      # before any work; run_check_paired checks the same for API callers
        seeds = check_design_seeds(parse_seeds(design_seeds, " (--design-seeds)"))
    except ValueError as exc:
        fail(str(exc))
    try:
        lo, hi = (int(v) for v in impacts.split("-"))
    except ValueError:
        fail(f"impacts={impacts!r} is not LO-HI (two integers, e.g. 6-8)")
    what = (f"{rows} of the pool's conditions a trial, paired design ({model}, resolution {resolution})"
            if simulator == "dem" else f"{lo}-{hi} impacts a trial")
    typer.echo(f"gap check: {trials} trials, seed {seed}, simulator {simulator}, {what}", err=True)
    try:
        summary, path = run_blind_check(trials, seed, surrogate, simulator, workers, data_dir, out,
                                        impacts=(rows, rows) if simulator == "dem" else (lo, hi),
                                        resolution=resolution, model=model, scheduler=scheduler,
                                        design_seeds=seeds, announce=lambda line: typer.echo(line, err=True))
    except (FileNotFoundError, SpecError, ValueError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {path}", err=True)
    if as_json:
        typer.echo(json.dumps({k: v for k, v in summary.items() if k != "trials_detail"}))
    else:
        typer.echo("\n".join(check_lines(summary)))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
