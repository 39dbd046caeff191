"""Errata of notes section 2 (optimisation and MPC).

Checked and found consistent (no row): the finite-horizon cost of 2.1,
``J(u_[1,T]) = sum_{k=1}^T g(x_k, u_k)`` with ``x_1`` the given initial state, weighs
every decision ``u_1..u_T`` directly; its last input only moves ``x_{T+1}``, which is
not costed, so without a terminal cost the optimal ``u_T`` is ``argmin_u g(x_T, u)``
(zero for ``x^2 + u^2``), as in the Riccati recursion with ``P_{T+1} = 0``.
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
        kind="index",
        notebook="02_optimisation_and_mpc",
    ),
    Erratum(
        id="2.2-applied-input-unweighted",
        section="2.2",
        location="receding-horizon cost at time k (and k+1)",
        notes_say=r"seek $u_{[k,T+k]}$ minimising "
        r"$J = \sum_{\ell=1}^{T} g(x_{k+\ell}, u_{k+\ell})$, then apply $u_k^*$",
        correction=r"seek $u_{[k,k+T-1]}$ minimising "
        r"$J = \sum_{\ell=0}^{T-1} g(x_{k+\ell}, u_{k+\ell})$ (optionally "
        r"$+\,V_f(x_{k+T})$), the receding copy of the 2.1 cost, then apply $u_k^*$; "
        r"equivalently $\sum_{\ell=1}^{T} g(x_{k+\ell}, u_{k+\ell-1})$",
        why=r"As printed, the applied input $u_k$ is not in the running cost at all (it acts "
        r"only through $x_{k+1}$) and $u_{k+T}$ moves no costed state. For "
        r"$x_{k+1} = a x_k + b u_k$ and $g = x^2 + r u^2$ the printed problem is solved, with "
        r"$J = 0$, by the dead-beat input $u_k = -a x_k / b$ for every $r > 0$ and every $T$: "
        r"the input weight has no effect on what is applied.",
        kind="index",
        notebook="02_optimisation_and_mpc",
    ),
]
