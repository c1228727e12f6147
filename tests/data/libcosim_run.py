"""libcosim runs for tests/test_export.py, in a process of their own: libcosim's worker threads must not live in
the test process, whose local Dask workers are forked from it (rhc.studies.engine).

``replay FMU TS INPUTS.json``: the controller FMU alone, its inputs set before each step by libcosim's override
manipulator; prints the commands (JSON). ``loop STRUCTURE DURATION``: ``rhc.studies.cosim.run_closed_loop``;
prints the record (JSON).
"""

import json
import sys


def replay(path: str, Ts: float, inputs: list) -> list[float]:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=round(Ts * 1e9))  # libcosim's time is in nanoseconds
    index = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name="rhc"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(index)}
    manipulator, observer = CosimManipulator.create_override(), CosimObserver.create_last_value()
    ex.add_manipulator(manipulator)
    ex.add_observer(observer)
    commands = []
    for meas, u_prev, psi_ref in inputs:
        manipulator.slave_boolean_values(index, [vr["measurement_valid"], vr["override"]],
                                         [meas is not None, u_prev is not None])
        if meas is not None:
            manipulator.slave_real_values(index, [vr[n] for n in ("p", "r", "phi", "psi")], meas)
        if u_prev is not None:
            manipulator.slave_real_values(index, [vr["u_prev"]], [u_prev])
        if psi_ref is not None:
            manipulator.slave_real_values(index, [vr["psi_ref"]], [psi_ref])
        if not ex.step():
            raise RuntimeError("libcosim's step failed")
        commands.append(observer.last_real_values(index, [vr["rudder_command"]])[0])
    return commands


if __name__ == "__main__":
    if sys.argv[1] == "replay":
        with open(sys.argv[4]) as fh:
            print(json.dumps(replay(sys.argv[2], float(sys.argv[3]), json.load(fh))))
    else:
        from rhc.studies.cosim import run_closed_loop

        rec = run_closed_loop(sys.argv[2], float(sys.argv[3]))
        print(json.dumps({"command": rec.command.tolist(), "roll": rec.roll.tolist(),
                          "used_fallback": rec.used_fallback.tolist(), "roll_rms": rec.roll_rms,
                          "fallback_count": rec.fallback_count}))
