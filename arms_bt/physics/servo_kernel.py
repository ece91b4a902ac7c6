"""The compiled servo loop: a run of servo updates in MuJoCo without a return to Python (numba; built ahead of time
by ``arms_bt.planning.compiled`` with the checker's kernel).

One update is what ``PhysicalWorld.track`` does in Python: write the update's sample to the actuators, hold a
held object's weight up (the payload controller's J^T (m g) at the object's centre of mass, from MuJoCo's own
``mj_jac``), then ``stride`` calls of MuJoCo's own ``mj_step`` (called through their C addresses: the same library
that the Python bindings call). After each update it stops, handing the state back to Python, at the first update
where the monitor could find something new: MuJoCo's contact pairs differ from those at the start (a touch, a lost
grasp, a contact that breaks the watch), a warning counter changed, a joint lags its sample by more than the
tracking bound, or simulated time reached ``t_stop`` (an observer's next sample). Between those the monitor's
Python check would return what it returned at the start (nothing), so skipping it changes nothing; the state
after every update is the one that the Python loop reaches, bit for bit.

MuJoCo keeps its contacts at the start of mjData's arena (``d->contact = d->arena``); the caller passes a view of
that memory, of the counters ``ncon .. nefc`` and of the warning counters.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from arms_bt.physics.servo import DONE, DUE, PAIRS, TRACKING, WARNING  # why a run of updates stopped


@intrinsic
def _call_step(typingctx, fn, m, d):
    """void mj_step(const mjModel*, mjData*) at address fn."""
    sig = types.void(types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(args[1], vp), builder.inttoptr(args[2], vp)])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _call_jac(typingctx, fn, m, d, jacp, point, body):
    """void mj_jac(const mjModel*, const mjData*, mjtNum* jacp, mjtNum* jacr (NULL), const mjtNum point[3], int body)."""
    sig = types.void(types.int64, types.int64, types.int64, types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        vp = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [vp, vp, vp, vp, vp, ir.IntType(32)])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        ptr = [builder.inttoptr(a, vp) for a in args[1:5]]
        builder.call(f, [ptr[0], ptr[1], ptr[2], ir.Constant(vp, None), ptr[3], builder.trunc(args[5], ir.IntType(32))])
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def servo(fn, ctrl, ctrl_idx, samples, k0, k1, stride, qpos, q_idx, bound, pay_i, pay_w, pay_adr, com, qfrc, jac,
          counts, con, con_stride, warn, clock, t_stop, trace_ctrl, trace_qfrc):
    """Updates k0 .. k1 - 1 of ``samples`` (one row per update: the values of the actuators ``ctrl_idx``).

    fn: int64 [mj_step, mj_jac, mjModel*, mjData*]. q_idx / samples' columns: the joints tracked (none: no
    tracking test). pay_i (e, 2): the object's root body and the hand's body per compensated hand; pay_w (e, 3) its
    weight [N]; pay_adr (e, dof) the arm's dofs. counts: int32 view of mjData's ncon ... ; con: int32 view of the
    contact array from contact 0's geom pair, contact i's at con[i * con_stride + 0/1] (read only while there are
    contacts); warn: MuJoCo's warning counters. clock [time, timestep]: simulated
    time, advanced as MuJoCo advances it (time += timestep). trace_ctrl / trace_qfrc: none, or a row per update
    for the commands it stepped with (ctrl and qfrc_applied; tools/replay.py). Returns (the next update, why it stopped).
    """
    step, jfn, m, d = fn[0], fn[1], fn[2], fn[3]
    n0 = counts[0]
    pairs0 = np.empty(2 * n0, dtype=np.int32)  # the contact pairs and warning counters as the updates begin
    for i in range(n0):
        pairs0[2 * i], pairs0[2 * i + 1] = con[i * con_stride], con[i * con_stride + 1]
    warn0 = warn.copy()
    jac_p = jac.ctypes.data
    for k in range(k0, k1):
        for c in range(ctrl_idx.shape[0]):
            ctrl[ctrl_idx[c]] = samples[k, c]
        for e in range(pay_i.shape[0]):
            _call_jac(jfn, m, d, jac_p, com.ctypes.data + pay_i[e, 0] * 24, pay_i[e, 1])
            w0, w1, w2 = pay_w[e, 0], pay_w[e, 1], pay_w[e, 2]
            for c in range(pay_adr.shape[1]):
                a = pay_adr[e, c]
                qfrc[a] = jac[0, a] * w0 + jac[1, a] * w1 + jac[2, a] * w2
        if trace_ctrl.shape[0]:
            trace_ctrl[k - k0, :] = ctrl
            trace_qfrc[k - k0, :] = qfrc
        for _ in range(stride):
            _call_step(step, m, d)
            clock[0] += clock[1]
        for i in range(warn.shape[0]):
            if warn[i] != warn0[i]:
                return k + 1, WARNING
        n = counts[0]
        if n != n0:
            return k + 1, PAIRS
        for i in range(n):
            if con[i * con_stride] != pairs0[2 * i] or con[i * con_stride + 1] != pairs0[2 * i + 1]:
                return k + 1, PAIRS
        worst = 0.0
        for i in range(q_idx.shape[0]):
            err = abs(qpos[q_idx[i]] - samples[k, i])
            if err > worst:
                worst = err
        if worst > bound:
            return k + 1, TRACKING
        if clock[0] + 1e-9 >= t_stop:
            return k + 1, DUE
    return k1, DONE
