"""Errata of notes section 4.6.4 (visual servoing).

Checked and found right (no row): the printed partitions ``L_{i,a}`` and ``L_{i,b}``, entry by
entry, for the camera twist ``(v, w)`` in the camera frame and points fixed in the world,
colatitude ``s^1 = arccos(z/r)`` and longitude ``s^2 = atan2(y, x)`` (sympy derivation and
finite differences of the true projection, ``tests/course/test_nb07_spherical_camera.py``). With the
opposite convention (``u`` the velocity of the target relative to the camera) every entry
changes sign: that is a convention difference, not an error.
"""

from nlctrl_helpers.errata import Erratum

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
        "feature has two coordinates, so there are 2N rows (as the notes say earlier, "
        r"$L_k \in 2N\times 6$). The printed matrix has no rotational columns at all.",
        category="index",
        notebook=_NB,
        kind="erratum",
        verdict="The printed matrix has no rotational blocks and the wrong size (N x 6 for 2N "
        "rows).",
    ),
    Erratum(
        id="4.6.4-transpose",
        section="4.6.4",
        location="proof of Lemma 4.1, expansion of $V_{k+1}$",
        notes_say=r"$V_{k+1} = s_k's_k + 2\bar L_k'(s_k - s^*) + \bar L_k'\bar L_k "
        r"- 2 s_k s^* + (s^*)'s^*$",
        correction=r"$V_{k+1} = s_k's_k + 2\bar L_k'(s_k - s^*) + \bar L_k'\bar L_k "
        r"- 2 s_k' s^* + (s^*)'s^*$",
        why=r"$s_k s^*$ of two column vectors is not defined; the cross term of "
        r"$(s_k - s^*)'(s_k - s^*)$ is the scalar $-2 s_k' s^*$. The next line of the proof "
        "is right.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="s_k s* of two column vectors is undefined; the cross term is -2 s_k' s*.",
    ),
    Erratum(
        id="4.6.4-pinv-order",
        section="4.6.4",
        location="pseudo-inverse control",
        notes_say=r"$\bar L_k = -\gamma \hat L_k^+ L_k e_k$ and "
        r"$\check L_k = (\hat L_k^+L_k)'(2I - \gamma\hat L_k^+ L_k)$",
        correction=r"$\bar L_k = L_k u_k\Delta T = -\gamma L_k L_k^+ e_k$, so "
        r"$\check L_k = \Pi'(2I - \gamma \Pi) = (2-\gamma)\Pi$ with the orthogonal projector "
        r"$\Pi = L_kL_k^+$ onto the range of $L_k$, and "
        r"$\bar L_k'(\bar L_k + 2e_k) = -\gamma(2-\gamma)\,\|\Pi e_k\|^2$",
        why=r"$L^+L$ is $6\times 6$ and cannot multiply the $2N$-vector $e_k$ (for $2N \ne 6$). "
        r"With the correct order the term is negative for $0<\gamma<2$ whenever "
        r"$\Pi e_k \ne 0$, however badly conditioned $L$ is. For square invertible $L$ both "
        r"orders give $I$, so the notes' special case $(2-\gamma)I$ is right.",
        category="derivation",
        notebook=_NB,
        kind="erratum",
        verdict="L^+ L is 6 x 6 and cannot multiply the 2N-vector e_k; the input gives L L^+ e_k.",
    ),
    Erratum(
        id="4.6.4-pd-claim",
        section="4.6.4",
        location="after the pseudo-inverse control",
        notes_say=r"the condition also holds as long as $\gamma$ keeps $\check L_k$ positive "
        "definite",
        correction=r"for $2N > 6$, $\check L_k = (2-\gamma)L_kL_k^+$ has rank at most 6 < 2N, "
        r"so it is **never** positive definite, whatever $\gamma$. The decrease holds iff "
        r"$0<\gamma<2$ and $L_k'e_k \ne 0$; at an error with $L_k'e_k = 0$, $e_k \ne 0$, no "
        r"input at all decreases the linear model's $V$ ($\bar L_k'(\bar L_k+2e_k) = "
        r"\|\bar L_k\|^2 \ge 0$): such points are where image-based servoing can get stuck.",
        why=r"$\Pi$ is a projector of rank $\le 6$; its null space is that of $L_k'$, and any "
        r"$\bar L_k = L_k u \Delta T$ is orthogonal to it.",
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="For 2N > 6 the matrix (2-gamma) L L^+ has rank <= 6 < 2N: never positive "
        "definite.",
    ),
    Erratum(
        id="4.6.4-lemma-claim",
        section="4.6.4",
        location="Lemma 4.1",
        notes_say=r"if $\bar L_k'(\bar L_k + 2e_k) < 0$ for all k then $|e_k|_1 \to 0$",
        correction=r"the condition gives $V_{k+1} < V_k$, so $V_k$ converges, but not "
        r"necessarily to 0; convergence to 0 needs a uniform decrease, e.g. "
        r"$\bar L_k'(\bar L_k+2e_k) \le -c\,\|e_k\|^2$ with a fixed $c>0$ (which the "
        r"pseudo-inverse law gives for square invertible $L_k$: $c = \gamma(2-\gamma)$). "
        "It is also a statement about the linearised model only.",
        why=r"A decreasing positive sequence can have a positive limit: "
        r"$u_k = -(\alpha_k/\Delta T)L^{-1}e_k$ with $\alpha_k = 2^{-(k+2)}$ meets the "
        r"condition at every step, yet $V_k \to V_0\prod_k(1-\alpha_k)^2 > 0$. Theorem 4.6 "
        r"needs the bound $\Delta V \le -a_3(\|e\|)$, which the lemma's condition does not give.",
        category="claim",
        notebook=_NB,
        kind="erratum",
        verdict="A strictly decreasing V_k can converge to a positive limit; the lemma's "
        "condition does not give e_k -> 0.",
    ),
]
