"""Errata of notes section 4.6.4 (visual servoing)."""

from . import Erratum

_NB = "07_visual_servoing"

ERRATA = [
    Erratum(
        id="4.6.4-stacked",
        section="4.6.4",
        location="stacked image Jacobian",
        notes_say=r"the complete '$N\times 6$' Jacobian has rows "
        r"$[L_{1,a}\ L_{2,a}], \dots, [L_{N,a}\ L_{N,a}]$",
        correction=r"$L = \begin{bmatrix} L_{1,a} & L_{1,b} \\ \vdots & \vdots \\ "
        r"L_{N,a} & L_{N,b}\end{bmatrix} \in \mathbb{R}^{2N\times 6}$",
        why="Row block i holds the translational and rotational parts of feature i; each "
        "feature has two coordinates, so there are 2N rows.",
        kind="index",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.4-pinv-order",
        section="4.6.4",
        location="pseudo-inverse control",
        notes_say=r"$\bar L_k = -\gamma \hat L_k^+ L_k e_k$ and "
        r"$\check L_k = (\hat L_k^+L_k)'(2I - \gamma\hat L_k^+ L_k)$",
        correction=r"$\bar L_k = L_k u_k\Delta T = -\gamma L_k L_k^+ e_k$, and since "
        r"$\Pi = L_kL_k^+$ is the orthogonal projector onto the range of $L_k$, "
        r"$\bar L_k'(\bar L_k + 2e_k) = -\gamma(2-\gamma)\,\|\Pi e_k\|^2$",
        why=r"$L^+L$ is $6\times 6$ and cannot multiply the $2N$-vector $e_k$. With the correct "
        r"order the decrease condition holds for $0<\gamma<2$ whenever $\Pi e_k \ne 0$, "
        "independent of how well conditioned L is.",
        kind="derivation",
        notebook=_NB,
    ),
    Erratum(
        id="4.6.4-lemma-claim",
        section="4.6.4",
        location="Lemma 4.1",
        notes_say=r"if $\bar L_k'(\bar L_k + 2e_k) < 0$ for all k then $|e_k|_1 \to 0$",
        correction=r"the condition gives $V_{k+1} < V_k$, so $V_k$ converges, but not "
        r"necessarily to 0; convergence to 0 needs a uniform decrease, e.g. "
        r"$\bar L_k'(\bar L_k+2e_k) \le -c\,\|e_k\|^2$ with $c>0$. For $2N>6$ the pseudo-inverse "
        r"law only removes the part of $e_k$ in the range of $L_k$.",
        why=r"A decreasing positive sequence can have a positive limit (e.g. decreases that "
        r"shrink like $2^{-k}$).",
        kind="claim",
        notebook=_NB,
    ),
]
