"""Errata of notes section 2 (optimisation and MPC)."""

from . import Erratum

ERRATA = [
    Erratum(
        id="2.2-horizon-index",
        section="2.2",
        location="receding-horizon cost at time k+1",
        notes_say=r"$J(u_{[\bar k, T+\bar k]}) = "
        r"\sum_{\ell=1}^{T} g(x_{\bar k+1}, u_{\bar k+\ell})$",
        correction=r"$J(u_{[\bar k, T+\bar k]}) = "
        r"\sum_{\ell=1}^{T} g(x_{\bar k+\ell}, u_{\bar k+\ell})$"
        r" (the state index must run with $\ell$, as in the cost at time $k$)",
        why=r"With $x_{\bar k+1}$ fixed, the cost would weigh one state $T$ times and ignore the "
        "rest of the predicted trajectory, so it would not be the shifted copy of the cost at k.",
        kind="index",
        notebook="02_optimisation_and_mpc",
    ),
]
