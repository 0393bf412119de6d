"""The reference of bench_pipeline: one drop reduced as decode | calib |
fftspec --lowpass dp_mmH2O=2.5 | kin do it, with NumPy and SciPy (Debian's
python3-numpy and python3-scipy; used by the benchmark only).  The same
stages and rules, done the way a NumPy user would:

  decode   the listing's bytes masked to 7 bits, fill dropped, lines split,
           data lines parsed, dumps kept apart and reconciled (agreeing bytes
           kept, differing ones marked), the 12-bit pairs unpacked, the
           bit-8 fault filter of the fault region's channels;
  calib    Table C4.9 (code to volts), then each sensor's curve inverted on
           the branch of the reading's direction (the hysteresis rule), a
           monotone cubic (SciPy's PCHIP: SciPy has no Steffen), the Pitot
           channel's zero and linear scale;
  fftspec  the Pitot signal low-passed at 2.5 Hz by truncating its Fourier
           series (rfft, irfft);
  kin      Eqns 2.21, C2.7, C2.9-C2.10 integrated by LSODA (Adams, as GSL's
           msadams) at the same tolerances, 1e-10, the inputs interpolated by
           one PCHIP over all channels, the TRPLS rate derivatives, w_N from
           the Pitot signal substituted until t_sub; the outputs every step.

It keeps the stages' data in memory (the C chain writes and reads a stream
between stages) and writes the kinematics as CSV to standard output.
Usage: numpy_chain.py LISTING LAYOUT CALIB_SET DROP_INI DP_ZERO_V"""
import configparser
import os
import re
import sys

import numpy as np
from scipy import integrate, interpolate


def ini(path):
    p = configparser.ConfigParser(inline_comment_prefixes=(";",), strict=False)
    p.read(path)
    return p


def num_range(text):
    a, b = text.split("-")
    return int(a, 16), int(b, 16)


# ---- decode --------------------------------------------------------------------------------

def decode(listing, layout):
    L = ini(layout)
    ram = num_range(L["memory"]["ram"])
    data = num_range(L["memory"]["data"])
    names = L["scan"]["channels"].split()
    mux = [int(m) for m in L["scan"]["mux"].split()]
    rate = float(L["scan"]["rate_hz"])
    fault = num_range(L["fault"]["region"])
    fault_ch = L["fault"]["channels"].split()
    thr = int(L["fault"]["threshold_counts"])
    added = int(L["fault"]["added_counts"])

    raw = np.fromfile(listing, dtype=np.uint8) & 0x7F
    raw = raw[(raw != 0) & (raw != 0x7F)]
    lines = raw.tobytes().decode("ascii").replace("\r\n", "\n").replace("\r", "\n").split("\n")
    data_line = re.compile(r"^\s*([0-9A-Fa-f]{3,8})(?:\s*:\s*|\s+)((?:[0-9A-Fa-f]{2}\s*){1,16})$")
    size = ram[1] - ram[0] + 1
    dumps, prev, new_dump = [], -1, True
    for line in lines:
        s = line.strip()
        if s.startswith(">"):
            new_dump = True
            continue
        m = data_line.match(line)
        if not m:
            continue
        addr = int(m.group(1), 16)
        b = bytes.fromhex(m.group(2))
        if new_dump or addr <= prev:
            dumps.append((np.zeros(size, np.uint8), np.zeros(size, bool)))
            new_dump = False
        prev = addr
        v, k = dumps[-1]
        v[addr - ram[0]:addr - ram[0] + len(b)] = np.frombuffer(b, np.uint8)
        k[addr - ram[0]:addr - ram[0] + len(b)] = True
    # reconcile: known in one dump, or the same in all that know it; else suspect
    values = np.stack([d[0] for d in dumps])
    known = np.stack([d[1] for d in dumps])
    first = np.argmax(known, axis=0)
    value = values[first, np.arange(size)]
    agree = np.all(~known | (values == value), axis=0)
    missing = ~np.any(known, axis=0)
    lo, hi = data[0] - ram[0], data[1] - ram[0] + 1
    stream, bad = value[lo:hi], (missing | ~agree)[lo:hi]
    nch = len(names)
    nframes = len(stream) // (3 * nch // 2)
    trip = stream[: nframes * 3 * nch // 2].reshape(-1, 3).astype(np.int32)
    codes = np.empty((trip.shape[0], 2), np.int32)
    codes[:, 0] = trip[:, 0] << 4 | trip[:, 1] >> 4
    codes[:, 1] = (trip[:, 1] & 15) << 8 | trip[:, 2]
    codes = codes.reshape(nframes, nch)
    trip_bad = bad[: nframes * 3 * nch // 2].reshape(-1, 3)
    flagged = np.column_stack([trip_bad[:, 0] | trip_bad[:, 1],
                               trip_bad[:, 1] | trip_bad[:, 2]]).reshape(nframes, nch)
    # the bit-8 fault: a reading built from a byte of the region, more than thr above
    # the channel's last uncorrected reading, lost `added`: sequential by nature
    i = np.arange(nframes * nch)
    first_byte = (data[0] + 3 * (i // 2) + i % 2).reshape(nframes, nch)
    in_region = (first_byte + 1 >= fault[0]) & (first_byte <= fault[1])
    codes = codes.astype(float)
    codes[flagged] = np.nan
    for c, name in enumerate(names):
        rows = np.flatnonzero(in_region[:, c])
        if name not in fault_ch or len(rows) == 0:
            continue
        col = codes[:, c]
        before = col[: rows[0]][~np.isnan(col[: rows[0]])]
        ref = before[-1] if len(before) else None
        for k in rows:
            x = col[k]
            if np.isnan(x):
                continue
            if ref is not None and x - ref > thr and x - added >= 0:
                col[k] = x - added
                continue
            ref = x
    t = np.arange(nframes) / rate
    return t, dict(zip(names, codes.T)), dict(zip(names, mux))


# ---- calib ---------------------------------------------------------------------------------

def branches(path):
    """(rising, falling): each (output, input) with output ascending"""
    head = open(path).readline().strip().split(",")
    d = np.genfromtxt(path, delimiter=",", skip_header=1)
    if head[0] == "step":  # a loop: points join the branches whose direction leads in or out
        ok = ~np.isnan(d[:, 1]) & ~np.isnan(d[:, 2])  # empty cells are left out
        x, y = d[ok, 1], d[ok, 2]
        into = np.sign(np.diff(x, prepend=x[0]))
        out = np.sign(np.diff(x, append=x[-1]))
        br = []
        for want in (1, -1):
            m = (into == want) | (out == want)
            bx, by = x[m], y[m]
            order = np.argsort(bx, kind="stable")
            bx, by = bx[order], by[order]
            step = np.median(np.abs(np.diff(x)))
            keep = np.concatenate(([True], np.diff(bx) > 0.1 * step))
            groups = np.cumsum(keep) - 1
            gx = np.bincount(groups, bx) / np.bincount(groups)
            gy = np.bincount(groups, by) / np.bincount(groups)
            br.append((gx, gy))
    else:
        br = [(d[:, 0], d[:, 1]), (d[:, 0], d[:, 2])]
    out = []
    for x, y in br:
        ok = ~np.isnan(x) & ~np.isnan(y)
        x, y = x[ok], y[ok]
        order = np.argsort(y)
        out.append(interpolate.PchipInterpolator(y[order], x[order], extrapolate=False))
    slope = 1 if (br[0][1][-1] - br[0][1][0]) * (br[0][0][-1] - br[0][0][0]) > 0 else -1
    return out[0], out[1], slope


def calib(t, codes, mux, set_path, dp_zero):
    S = ini(set_path)
    folder = os.path.dirname(set_path)
    table = np.genfromtxt(os.path.join(folder, S["acquisition"]["table"].split()[0]),
                          delimiter=",", skip_header=1)
    zero = dict(zip(table[:, 0].astype(int), table[:, 1]))
    per = dict(zip(table[:, 0].astype(int), table[:, 2]))
    out = {}
    for name, code in codes.items():
        sec = S["channel " + name]
        bad = np.isnan(code) | (code == 0) | (code == 4095)
        volts = (code - zero[mux[name]]) * per[mux[name]] * 1e-3
        volts[bad] = np.nan
        if "curve" in sec:
            rising, falling, slope = branches(os.path.join(folder, sec["curve"].split()[0]))
            y = volts * float(sec.get("curve_per_volt", "1").split()[0])
            d = np.sign(np.diff(y, prepend=np.nan)) * slope  # the hysteresis rule
            d[np.isnan(d) | (d == 0)] = np.nan
            idx = np.where(~np.isnan(d), np.arange(len(d)), 0)
            np.maximum.accumulate(idx, out=idx)  # a reading equal to the last keeps its direction
            direction = d[idx]
            x = np.where(direction > 0, rising(y), falling(y))
            x = np.where(np.isnan(direction), 0.5 * (rising(y) + falling(y)), x)
            out[sec["column"].split()[0]] = x * float(sec["per_curve_input"].split()[0])
        elif "linear" in sec:
            pts = np.genfromtxt(os.path.join(folder, sec["linear"].split()[0]), delimiter=",",
                                skip_header=1)
            scale = np.dot(pts[:, 0], pts[:, 1]) / np.dot(pts[:, 0], pts[:, 0])
            out[sec["column"].split()[0]] = scale * (volts - dp_zero)
        else:
            out[sec["column"].split()[0]] = volts
    return out


# ---- fftspec -------------------------------------------------------------------------------

def lowpass(x, rate, cutoff):
    X = np.fft.rfft(x)
    X[np.fft.rfftfreq(len(x), 1 / rate) >= cutoff] = 0
    return np.fft.irfft(X, len(x))


# ---- kin -----------------------------------------------------------------------------------

def kin(t, si, drop):
    D = ini(drop)
    deg = np.pi / 180
    g = float(D["imu"]["g_m_s2"].split()[0])
    pos = np.array([[float(v) for v in D["imu"][k + "_position_m"].split(";")[0].split()]
                    for k in ("ax", "ay", "az")])
    bias = {k: float(v.split()[0]) for k, v in D["bias"].items()}
    P = D["pitot"]
    F1, F2 = float(P["F1"].split()[0]), float(P["F2"].split()[0])
    F2_t0, F2_t1 = (float(v) for v in P["F2_ramp_s"].split(";")[0].split())
    rho = float(P["pressure_hPa"].split()[0]) * 100 / (287.05 * (float(P["temperature_C"].split()[0]) + 273.15))
    t_sub = float(P["substitute_until_s"].split()[0])
    z_ref = float(D["points"]["reference_z_m"].split()[0])
    z_cp = float(D["points"]["cp_z_m"].split()[0])
    z_nose = float(D["points"]["nose_z_m"].split()[0])
    z0 = float(D["initial"]["suspension_above_O_m"].split()[0])
    step = float(D["output"]["step_s"].split()[0])
    cols = ["p_rad_s", "q_rad_s", "r_rad_s", "ax_m_s2", "ay_m_s2", "az_m_s2", "dp_mmH2O"]
    x = np.stack([si[c] + bias.get(c, 0.0) for c in cols], axis=1)
    dt = np.diff(t)
    s = np.diff(x[:, :3], axis=0) / dt[:, None]
    back, fwd = np.vstack([s[:1], s]), np.vstack([s, s[-1:]])
    trpls = np.where(back * fwd > 0, 0.5 * (back + fwd), 0.0)  # the TRPLS rule (3.8.3)
    trpls[0], trpls[-1] = s[0], s[-1]
    f = interpolate.PchipInterpolator(t, np.hstack([x, trpls]), extrapolate=False)
    ddp = f.derivative()

    def inputs(tt):
        tt = min(max(tt, t[0]), t[-1])
        v = f(tt)
        dp = v[6] * 9.80665
        F2t = 1.0 if tt <= F2_t0 else F2 if tt >= F2_t1 else 1 + (F2 - 1) * (tt - F2_t0) / (F2_t1 - F2_t0)
        wN = F1 * F2t * np.sqrt(2 * dp / rho) if dp > 0 else np.nan
        return v, wN

    def rhs(tt, y, sub):
        v, wN = inputs(tt)
        p, q, r, ax, ay, az, _, pd, qd, rd = v
        phi, th, psi, u, vv, w = y[:6]
        sph, cph, sth, cth, sps, cps = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th), np.sin(psi), np.cos(psi)
        if sub and not np.isnan(wN):
            w = wN
        dy = np.empty(9)
        dy[0] = p + (q * sph + r * cph) * np.tan(th)
        dy[1] = q * cph - r * sph
        dy[2] = (q * sph + r * cph) / cth
        dy[3] = ax + pos[0, 0] * (q * q + r * r) - pos[0, 1] * (p * q - rd) - pos[0, 2] * (r * p + qd) - g * sth - (q * w - r * vv)
        dy[4] = ay + pos[1, 1] * (r * r + p * p) - pos[1, 2] * (q * r - pd) - pos[1, 0] * (p * q + rd) + g * sph * cth + (p * w - r * u)
        dy[5] = 0.0 if sub else az + pos[2, 2] * (p * p + q * q) - pos[2, 0] * (r * p - qd) - pos[2, 1] * (q * r + pd) + g * cph * cth - (p * vv - q * u)
        L = np.array([[cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps],
                      [cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps],
                      [-sth, sph * cth, cph * cth]])
        dy[6:] = L @ np.array([u + q * z_ref, vv - p * z_ref, w])
        return dy

    phi0, th0, psi0 = (float(D["initial"][k].split()[0]) * deg for k in ("phi_deg", "theta_deg", "psi_deg"))
    v0, _ = inputs(t[0])
    y0 = np.array([phi0, th0, psi0, v0[1] * z0, -v0[0] * z0, 0, 0, 0, 0.0])
    sf, cf, st, ct = np.sin(phi0), np.cos(phi0), np.sin(th0), np.cos(th0)
    y0[6:] = np.array([cf * st * np.cos(psi0) + sf * np.sin(psi0), cf * st * np.sin(psi0) - sf * np.cos(psi0), cf * ct]) * z_ref
    t_end = t[-1] - 0.2
    out_t = t[0] + step * np.arange(int(np.floor((t_end - t[0]) / step + 1e-9)) + 1)
    parts, y = [], y0
    for a, b, sub in ((t[0], min(t_sub, t_end), True), (min(t_sub, t_end), t_end, False)):
        te = out_t[(out_t >= a - 1e-12) & (out_t <= b + 1e-12)]
        if sub is False and parts:
            te = te[te > a + 1e-12]
        if b <= a or len(te) == 0:
            continue
        sol = integrate.solve_ivp(rhs, (a, b), y, method="LSODA", t_eval=te, rtol=1e-10, atol=1e-10, args=(sub,))
        parts.append((sol.t, sol.y))
        y = sol.sol(b) if sol.sol is not None else sol.y[:, -1].copy()
        if sub:
            _, wN = inputs(b)
            if not np.isnan(wN):
                y[5] = wN
    tt = np.concatenate([p[0] for p in parts])
    Y = np.hstack([p[1] for p in parts])
    V = np.array([inputs(x)[0] for x in tt])
    wN = np.array([inputs(x)[1] for x in tt])
    phi, th, psi, u, vv, w, X, Yy, Z = Y
    w = np.where((tt < t_sub) & ~np.isnan(wN), wN, w)
    p, q, r = V[:, 0], V[:, 1], V[:, 2]
    ucp, vcp = u + q * z_cp, vv - p * z_cp
    un, vn = u + q * z_nose, vv - p * z_nose
    sph, cph, sth, cth, sps, cps = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th), np.sin(psi), np.cos(psi)
    L02, L12, L22 = cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth
    om = np.stack([cth * cps * p + (sph * sth * cps - cph * sps) * q + L02 * r,
                   cth * sps * p + (sph * sth * sps + cph * cps) * q + L12 * r,
                   -sth * p + sph * cth * q + L22 * r])
    d = 180 / np.pi
    return np.column_stack([tt, phi * d, th * d, psi * d, p, q, r, u, vv, w, X, Yy, Z, u + q * z_ref,
                            vv - p * z_ref, w, np.sqrt(ucp ** 2 + vcp ** 2 + w ** 2),
                            np.arctan2(ucp, w) * d, np.arctan2(vcp, ucp) * d,
                            np.sqrt(un ** 2 + vn ** 2 + w ** 2), np.arctan2(np.hypot(un, vn), w) * d,
                            wN, np.arccos(np.clip(L22, -1, 1)) * d, np.arctan2(L12, L02) * d,
                            om[0], om[1], om[2], np.hypot(om[0], om[1]),
                            np.arctan2(om[1], om[0]) * d])


def main():
    listing, layout, calib_set, drop, dp_zero = sys.argv[1:6]
    t, codes, mux = decode(listing, layout)
    si = calib(t, codes, mux, calib_set, float(dp_zero))
    si["dp_mmH2O"] = lowpass(si["dp_mmH2O"], 1 / (t[1] - t[0]), 2.5)
    rows = kin(t, si, drop)
    np.savetxt(sys.stdout, rows, fmt="%.17g", delimiter=",",
               header="t_s,phi_deg,theta_deg,psi_deg,p_rad_s,q_rad_s,r_rad_s,u_O_m_s,v_O_m_s,"
                      "w_O_m_s,X_P_m,Y_P_m,Z_P_m,u_P_m_s,v_P_m_s,w_P_m_s,V_cp_m_s,alpha_cp_deg,"
                      "beta_cp_deg,V_nose_m_s,alpha_r_nose_deg,w_N_m_s,attitude_deg,gamma_deg,"
                      "omega_X_rad_s,omega_Y_rad_s,omega_Z_rad_s,omega_XY_rad_s,delta_deg",
               comments="")


main()
