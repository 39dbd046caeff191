"""Errata of notes section 2 (optimisation and MPC).

Checked and found consistent (no row): the finite-horizon cost of 2.1,
``J(u_[1,T]) = sum_{k=1}^T g(x_k, u_k)`` with ``x_1`` the given initial state, weighs
every decision ``u_1..u_T`` directly; its last input only moves ``x_{T+1}``, which is
not costed, so without a terminal cost the optimal ``u_T`` is ``argmin_u g(x_T, u)``
(zero for ``x^2 + u^2``), as in the Riccati recursion with ``P_{T+1} = 0``.

Section 1 was read line by line too, and has no row: its feedforward algebra is right, and
"in the second last step, we have used r(k+1) = Ar(k) + Bu_ff(k)" reads correctly as the
second last *line*, to which the relation is applied to reach the last one.
"""

from nlctrl_helpers.errata import Erratum

ERRATA = [
    Erratum(
        id="2.2-horizon-index",
        section="2.2",
        location="receding-horizon cost at time k+1",
        notes_say=r"$J(u_{[\bar k, T+\bar k]}) = "
        r"\sum_{\ell=1}^{T} g(x_{\bar k+1}, u_{\bar k+\ell})$",
        correction=r"$J(u_{[\bar k, T+\bar k]}) = "
        r"\sum_{\ell=1}^{T} g(x_{\bar k+\ell}, u_{\bar k+\ell})$"
        r" (the state index must run with $\ell$, as in the cost at time $k$; the input "
        r"index has a separate problem, see erratum 2.2-applied-input-unweighted)",
        why=r"With $x_{\bar k+1}$ fixed, the cost would weigh one state $T$ times and ignore the "
        "rest of the predicted trajectory, so it would not be the shifted copy of the cost at k.",
        category="index",
        notebook="02_optimisation_and_mpc",
        kind="erratum",
        verdict="The printed sum holds one state, x_{k+1}, fixed for all T terms: it is not the "
        "cost at time k shifted by one.",
    ),
    Erratum(
        id="2.2-applied-input-unweighted",
        section="2.2",
        location="receding-horizon cost at time k (and k+1)",
        notes_say=r"seek $u_{[k,T+k]}$ minimising "
        r"$J = \sum_{\ell=1}^{T} g(x_{k+\ell}, u_{k+\ell})$, then apply $u_k^*$",
        correction=r"seek $u_{[k,k+T-1]}$ minimising "
        r"$J = \sum_{\ell=0}^{T-1} g(x_{k+\ell}, u_{k+\ell})$ (optionally "
        r"$+\,V_f(x_{k+T})$), the receding copy of the 2.1 cost, then apply $u_k^*$. The "
        r"shifted-input form $\sum_{\ell=1}^{T} g(x_{k+\ell}, u_{k+\ell-1})$ is a *different* "
        r"problem: for $g = q(x) + r(u)$ it adds the terminal cost $q(x_{k+T})$ and drops the "
        r"constant $q(x_k)$",
        why=r"As printed, the applied input $u_k$ is not in the running cost at all (it acts "
        r"only through $x_{k+1}$) and $u_{k+T}$ moves no costed state. For "
        r"$x_{k+1} = a x_k + b u_k$ and $g = x^2 + r u^2$ the printed problem is solved, with "
        r"$J = 0$, by the dead-beat input $u_k = -a x_k / b$ for every $r > 0$ and every $T$: "
        r"the input weight has no effect on what is applied. (With $a = 1.2$, $b = 0.5$, "
        r"$r = 0.3$, $T = 2$, $x_k = 1$ the corrected cost applies $u_k = -1.091$, the "
        r"shifted-input form $-1.435$.)",
        category="index",
        notebook="02_optimisation_and_mpc",
        kind="erratum",
        verdict="As printed the applied input u_k has no running cost, so the input weight never "
        "changes what is applied (dead beat for every r).",
    ),
    Erratum(
        id="2.2-stabilising",
        section="2.2",
        location="after the receding-horizon cost",
        notes_say=r"'it can be shown under some mild assumptions' that the receding-horizon "
        "controller is 'a stabilising control solution'",
        correction=r"stability is not a mild matter: the standard results need a terminal cost "
        r"or terminal constraint (e.g. $V_f$ the infinite-horizon cost, or $x_{k+T} = 0$), or a "
        r"horizon long enough for the plant at hand. Without them a short horizon can leave "
        r"the closed loop unstable.",
        why=r"For $x_{k+1} = 2x_k + u_k$, $g = x^2 + u^2$ and no terminal cost the receding "
        r"law $u_k = -K_T x_k$ gives the closed-loop pole $2$ for $T = 1$ ($u = 0$), $1$ for "
        r"$T = 2$ (not asymptotically stable) and $1/2$ for $T = 3$, the first stable one.",
        category="claim",
        notebook="02_optimisation_and_mpc",
        kind="erratum",
        verdict="With the notes' cost and no terminal ingredient, horizons 1 and 2 do not "
        "stabilise x+ = 2x + u: the claim needs assumptions that are not mild.",
    ),
]
