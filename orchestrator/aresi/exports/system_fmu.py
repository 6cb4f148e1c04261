"""The whole nominal Ares-I system as one FMU (AresISystem.fmu), for tools that take a single FMU.

Made with fmu-manipulation-toolbox's FMU container: a C runtime that embeds the five role FMUs,
steps them at 0.01 s with the nominal wiring (its default parallel schedule, the Jacobi scheme of
our own master), and exposes, under "role.variable" names, the outputs a user plots and the
parameters a user tunes. The container writes no units; they are copied into its model
description from the embedded FMUs' own, so an importer can convert them.
"""

from __future__ import annotations

import logging
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from aresi_cosim.fmus.build import FMI3_DIR, build_fmi3, claim, part_name, record
from aresi_cosim.fmus.loader import CONFIG_NAME, config_text, variable_lines

from ...cosim.archive import PrivateDir
from ..system.catalogue import NOMINAL_STEP_S as STEP, NOMINAL_STOP_S as STOP, WRAPPERS
from ..system.roles import aresi_wiring_for
from ..runs.runner import scenario_parameters
from ..system.scenarios import get_scenario

NAME = "AresISystem"
CONTAINER_RUNTIME = "libfmu-container.so"  # the container's runtime, behind our loader in binaries/linux64
# What the container's runtime logs as it starts, under statuses that say warning and error though
# nothing is wrong (its version, its threading mode, a trace of its solver set-up): passed on to a host
# that asks for every message, as the information they are.
CONTAINER_NOTES = ("FMUContainer 'V2.0'", "Solver configure....", "Container use PARALLEL mode with MONO thread.")

OUTPUTS = {
    "vehicle": ["r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y", "v_eci_z", "altitude", "latitude",
                "pos_pad_up", "pos_pad_east", "pos_pad_north", "q1", "q2", "q3", "q4", "p", "q", "r", "alpha",
                "beta", "mach", "qbar", "v_rel", "thrust", "delta_y", "delta_z", "mass"],
    "guidance": ["q1c", "q2c", "q3c", "q4c", "phase", "launch_azimuth"],
    "controller": ["delta_y_cmd", "delta_z_cmd", "T_rcs_cmd", "q1e", "q2e", "q3e", "q4e"],
    "rcs": ["T_rcs"],
    "flex": ["theta_b_x", "theta_b_y", "theta_b_z", "eta_1", "eta_2", "eta_3", "pm", "qm", "rm"],
}
PARAMETERS = {
    "vehicle": ["thrust_scale", "inertia_scale", "cn_alpha_scale", "cg_shift", "wind_peak_speed",
                "wind_peak_altitude", "wind_shear_thickness", "wind_decay_thickness", "wind_surface_speed",
                "wind_from_azimuth", "gust_speed", "gust_center_altitude", "gust_thickness"],
    "controller": ["Kpx", "Kdx", "Kpy", "Kiy", "Kdy", "Kpz", "Kdz", "nmp_filters", "K_alpha"],
    "rcs": ["T_max"],
    "flex": ["modes_enabled", "zeta"],
}
INPUTS = {"rcs": ["T_disturbance"]}


class SystemFmuError(RuntimeError):
    """The container tool refused the system; the message says why."""


def _complete(md_xml: bytes, embedded: dict) -> bytes:
    """The container's model description with each Real's unit, and the units' definitions, taken
    from the embedded FMUs (embedded: file name -> its modelDescription.xml root), our licence and
    the nominal ascent's default experiment."""
    root = ET.fromstring(md_xml)
    unit_of, definitions = {}, {}
    for fmu_file, md in embedded.items():
        role = next(r for r, (_, name) in WRAPPERS.items() if f"{name}.fmu" == fmu_file)
        for u in md.iter("Unit"):
            definitions.setdefault(u.get("name"), u)
        for sv in md.iter("ScalarVariable"):
            real = sv.find("Real")
            if real is not None and real.get("unit"):
                unit_of[f"{role}.{sv.get('name')}"] = real.get("unit")
                unit_of[f"{Path(fmu_file).stem.lower()}.{sv.get('name')}"] = real.get("unit")
    used = set()
    for sv in root.iter("ScalarVariable"):
        real = sv.find("Real")
        unit = unit_of.get(sv.get("name"))
        if real is not None and unit:
            real.set("unit", unit)
            used.add(unit)
    units = ET.Element("UnitDefinitions")
    for name in sorted(used):
        units.append(definitions[name])
    cosim = root.find("CoSimulation")
    root.insert(list(root).index(cosim) + 1, units)
    _declare_dependencies(root, embedded)
    experiment = root.find("DefaultExperiment")  # the container's stop time is not the ascent's
    experiment.set("startTime", "0.0")
    experiment.set("stopTime", repr(STOP))
    experiment.set("stepSize", repr(STEP))
    root.set("author", "aresi-cosim developers")
    root.set("license", "BSD-3-Clause")
    root.set("copyright", "Copyright (c) 2026, the aresi-cosim developers; see the embedded FMUs")
    root.set("description", "The nominal Ares-I first-stage ascent: vehicle, guidance, flight controller, RCS and "
                            "flex/sensor FMUs wired as in AresI.ssp, stepped at 0.01 s")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _inner_dependencies(embedded: dict, kind: str) -> dict:
    """{(role, output): {input, ...}} from each embedded FMU's ModelStructure (Outputs or
    InitialUnknowns): the inputs of its own that each output declares."""
    deps = {}
    for fmu_file, md in embedded.items():
        role = next(r for r, (_, name) in WRAPPERS.items() if f"{name}.fmu" == fmu_file)
        names = [sv.get("name") for sv in md.iter("ScalarVariable")]
        causality = {sv.get("name"): sv.get("causality") for sv in md.iter("ScalarVariable")}
        for u in md.find("ModelStructure").find(kind).iter("Unknown"):
            listed = [names[int(i) - 1] for i in (u.get("dependencies") or "").split()]
            deps[(role, names[int(u.get("index")) - 1])] = {n for n in listed if causality[n] == "input"}
    return deps


def _declare_dependencies(root, embedded: dict) -> None:
    """The system's Outputs and InitialUnknowns with their dependencies, from the embedded FMUs' own and
    the inner connections. While stepping, the container moves values between its FMUs only when it
    steps them, so an output depends directly on a system input only inside one FMU (the RCS's
    delivered torque on the disturbance). At initialization, a system input reaches every output the
    inner graph leads it to, and every output depends on the parameters (all initial="exact")."""
    index = {sv.get("name"): k + 1 for k, sv in enumerate(root.iter("ScalarVariable"))}
    name_at = {k: n for n, k in index.items()}
    causality = {sv.get("name"): sv.get("causality") for sv in root.iter("ScalarVariable")}
    inputs = {(r, n): f"{r}.{n}" for r, ns in INPUTS.items() for n in ns}
    params = sorted(index[n] for n, c in causality.items() if c == "parameter")
    step = _inner_dependencies(embedded, "Outputs")
    init = _inner_dependencies(embedded, "InitialUnknowns")
    conns = aresi_wiring_for(lambda i, v: True).connections
    reach = {}  # system input -> the inner (role, var) it reaches at initialization
    for src, name in inputs.items():
        seen, todo = set(), [src]
        while todo:
            node = todo.pop()
            if node in seen:
                continue
            seen.add(node)
            todo += [out for out, ins in init.items() if out[0] == node[0] and node[1] in ins]
            todo += [(c.dst, c.dst_var) for c in conns if (c.src, c.src_var) == node]
        reach[name] = seen
    ms = root.find("ModelStructure")
    for kind in ("Outputs", "InitialUnknowns"):
        for u in ms.find(kind).iter("Unknown"):
            name = name_at[int(u.get("index"))]
            role, _, var = name.partition(".")
            if kind == "Outputs":
                deps = [index[inputs[(role, d)]] for d in sorted(step.get((role, var), ())) if (role, d) in inputs]
            else:
                deps = params + [index[n] for n, nodes in reach.items() if (role, var) in nodes]
            u.set("dependencies", " ".join(map(str, sorted(set(deps)))))


def build_system_fmu(fmu_dir: Path, out: Path | None = None, quiet: bool = True) -> Path:
    """Build AresISystem.fmu from the role FMUs in fmu_dir; return its path."""
    from fmu_manipulation_toolbox.container import FMUContainer, FMUContainerError

    fmu_dir = Path(fmu_dir)
    out = Path(out) if out else fmu_dir / f"{NAME}.fmu"
    claim(out)  # the user's own file of that name is never replaced
    files = {role: f"{name}.fmu" for role, (_, name) in WRAPPERS.items()}
    params = scenario_parameters(get_scenario("nominal"))
    tool_log = logging.getLogger("fmu_manipulation_toolbox")
    level = tool_log.level
    if quiet:
        tool_log.setLevel(logging.ERROR)  # it lists every unconnected output at INFO
    try:
        with PrivateDir("system") as tmp:
            work = Path(tmp)
            for f in files.values():
                shutil.copy2(fmu_dir / f, work / f)
            c = FMUContainer(NAME, work, fmi_version=2)
            for f in files.values():
                c.get_fmu(f)
            wiring = aresi_wiring_for(lambda i, v: True)
            for k in wiring.connections:
                if (k.factor, k.offset) != (1.0, 0.0):
                    raise SystemFmuError(f"{k}: the container has no linear transformation for a connection")
                c.add_link(files[k.src], k.src_var, files[k.dst], k.dst_var)
            for role, names in OUTPUTS.items():
                for n in names:
                    c.add_output(files[role], n, f"{role}.{n}")
            for exposed in (PARAMETERS, INPUTS):
                for role, names in exposed.items():
                    for n in names:
                        c.add_input(f"{role}.{n}", files[role], n)
            for role, values in params.items():
                for n, v in values.items():
                    c.add_start_value(files[role], n, str(v))
            for (role, n), v in wiring.held_inputs.items():
                if n not in INPUTS.get(role, []):
                    c.add_start_value(files[role], n, str(v))
            c.make_fmu(f"{NAME}.fmu", step_size=STEP)
            built = work / f"{NAME}.fmu"
            embedded = {f: ET.fromstring(zipfile.ZipFile(work / f).read("modelDescription.xml"))
                        for f in files.values()}
            # the loader every role FMU carries: the same binary, not a second compilation
            vehicle = WRAPPERS["vehicle"][1]
            the_loader = zipfile.ZipFile(work / files["vehicle"]).read(f"binaries/linux64/{vehicle}.so")
            part = part_name(out)
            with zipfile.ZipFile(built) as src, zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as dst:
                md = _complete(src.read("modelDescription.xml"), embedded)
                for item in src.infolist():
                    data = src.read(item)
                    if item.filename == "modelDescription.xml":
                        data = md
                    elif item.filename == f"binaries/linux64/{NAME}.so":
                        # the container's runtime goes behind our loader, as pythonfmu's does in the role
                        # FMUs: the same guard of the state machine, the handles and the values
                        item.filename = f"binaries/linux64/{CONTAINER_RUNTIME}"
                        dst.writestr(item, data)
                        loader = zipfile.ZipInfo(f"binaries/linux64/{NAME}.so", item.date_time)
                        loader.external_attr = item.external_attr
                        dst.writestr(loader, the_loader, zipfile.ZIP_DEFLATED)
                        continue
                    dst.writestr(item, data)
                categories = [c.get("name") for c in ET.fromstring(md).iter("Category")]
                cfg = config_text(ET.fromstring(md).get("guid"), categories, variables=variable_lines(md),
                                  inner=CONTAINER_RUNTIME, python=False, inner_formats=True, notes=CONTAINER_NOTES)
                dst.writestr(zipfile.ZipInfo(f"resources/{CONFIG_NAME}", (2020, 1, 1, 0, 0, 0)), cfg)
            part.replace(out)
            record(out)
            build_fmi3(out, out.parent / FMI3_DIR / out.name)
    except FMUContainerError as exc:
        raise SystemFmuError(f"{NAME}.fmu: fmu-manipulation-toolbox refused the system: {exc}") from None
    finally:
        tool_log.setLevel(level)
    return out
