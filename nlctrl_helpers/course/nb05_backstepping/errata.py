"""Errata of notes sections 4.6.1-4.6.2 (backstepping)."""

from nlctrl_helpers.errata import Erratum

_NB = "05_backstepping"

ERRATA = [
    Erratum(
        id="4.6.1-closed-loop",
        section="4.6.1",
        location="virtual controller",
        notes_say=r"'we obtain in closed loop $\phi(\xi) = -k_1\xi$'",
        correction=r"with $\eta = \phi(\xi)$ the closed loop is $\dot\xi = -k_1\xi$ "
        r"($\phi$ itself is $-\xi^4 - \sin\xi - k_1\xi$)",
        why=r"Substituting $\eta = \phi(\xi)$ into (4.29) cancels $\xi^4 + \sin\xi$ and leaves "
        r"$\dot\xi = -k_1\xi$.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="phi(xi) = -k_1 xi is false (phi has the xi^4 + sin xi terms); the closed loop is"
        " xi' = -k_1 xi.",
    ),
    Erratum(
        id="4.6.1-v1dot",
        section="4.6.1",
        location="derivative of the first Lyapunov function",
        notes_say=r"$\dot V_i(\xi) = \xi\dot\xi = -k_2\xi^2$",
        correction=r"$\dot V_1(\xi) = \xi\dot\xi = -k_1\xi^2$ (the function printed as $V_i$ "
        r"is the $V_1$ of the composite $V = V_1 + \tfrac12 z^2$)",
        why=r"Only $k_1$ appears in the virtual loop $\dot\xi = -k_1\xi$; $k_2$ is introduced "
        "later, in the second step.",
        category="index",
        notebook=_NB,
        kind="erratum",
        verdict="Only k_1 appears in the virtual loop: V_1' = -k_1 xi^2, not -k_2 xi^2.",
    ),
    Erratum(
        id="4.6.1-nu",
        section="4.6.1",
        location="control law (4.33)",
        notes_say=r"$\nu = -\xi - (4\xi^3 + \cos\xi + k_1)(z - k_1\xi) - k_2\nu$",
        correction=r"$\nu = -\xi - (4\xi^3 + \cos\xi + k_1)(z - k_1\xi) - k_2 z$",
        why=r"The law must make the bracket in $\dot V$ equal $-k_2 z$, giving "
        r"$\dot V = -k_1\xi^2 - k_2 z^2$; as printed, $\nu$ appears on both sides.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="nu on both sides of (4.33): the last term must be -k_2 z.",
    ),
    Erratum(
        id="4.6.1-stiff",
        section="4.6.1",
        location="MATLAB simulation, figure 7",
        notes_say="'The problem is slightly stiff, so ode23 is more reliable than ode45.'",
        correction=r"measured on this example: along the trajectory the Jacobian's eigenvalues "
        r"stay "
        r"below 30 in magnitude (about 5 after the first second); in $(\xi, z)$ the loop is "
        r"linear with eigenvalues $-5 \pm i$; at MATLAB's default tolerances RK45 (the "
        r"Dormand-Prince pair of ode45) is more accurate here than RK23 (the Bogacki-Shampine "
        r"pair of ode23), and at the same work (fixed steps, RK45 at twice RK23's step: 6 and 3 "
        r"evaluations per step) its error is roughly 10 to 50 times smaller. So ode45 serves "
        r"this example well.",
        why=r"'Slightly stiff' and 'more reliable' are judgements; in $(\xi, z)$ the exact "
        r"solution is a matrix exponential, so every solver can be measured against it.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="'Slightly stiff' and 'more reliable' are judgements, not false statements; "
        "the row measures them on this example.",
    ),
    Erratum(
        id="4.6.1-matlab-y0",
        section="4.6.1",
        location="MATLAB code for figure 7",
        notes_say=r"<code>Y0=[1.8, 7.4]';</code> ... "
        r"<code>ode23(@Ex1p1closedloop,TSPAN,YO');</code>",
        correction=r"<code>[TOUT,YOUT] = ode23(@Ex1p1closedloop,TSPAN,Y0);</code> (digit zero in "
        r"Y0; ODEFUN is never used, and the function Ex1p1closedloop is not listed in the notes: "
        r"it is the closed loop (4.29)-(4.30) with (4.33))",
        why=r"YO (letter O) is never defined, so the printed call stops with an "
        r"undefined-variable error.",
        category="typo",
        notebook=_NB,
        kind="erratum",
        verdict="YO (letter O) is undefined, so the printed MATLAB stops with an error.",
    ),
    Erratum(
        id="4.6.2-phidot-sign",
        section="4.6.2",
        location="general backstepping design",
        notes_say=r"$\dot V = -k_1\xi^2 + z(\xi + \dot\phi(\xi) + \nu)$ and "
        r"$\nu = -\xi - \dot\phi(\xi) - k_2 z$",
        correction=r"$\dot z = \nu - \dot\phi$, so $\dot V = -k_1\xi^2 + z(\xi - \dot\phi + \nu)$ "
        r"and $\nu = -\xi + \dot\phi - k_2 z$, with "
        r"$\dot\phi = \phi'(\xi)\,(f(\xi) + \eta)$",
        why=r"$z = \eta - \phi(\xi)$ differentiates to $\dot z = \dot\eta - \dot\phi$. The "
        r"4.6.1 example has the sign right: there $-\dot\phi = (4\xi^3+\cos\xi+k_1)\dot\xi$.",
        category="sign",
        notebook=_NB,
        kind="erratum",
        verdict="z = eta - phi gives z' = nu - phi', so the printed +phi' (and the law built on "
        "it) has the wrong sign.",
    ),
    Erratum(
        id="4.6.2-f0",
        section="4.6.2",
        location="general backstepping design, conclusion",
        notes_say=r"'where we assume that f(.) is C1' ... 'Theorem 4.3 can be applied and "
        r"stability established'",
        correction=r"in the design's coordinates $(\xi, z)$ this holds for every $C^1$ $f$: $V$ is "
        r"positive definite about $\xi = z = 0$ and Theorem 4.3 applies there. Back in "
        r"$(\xi, \eta)$ that point is $(0, -f(0))$, the origin only when $f(0) = 0$ (true in "
        r"4.6.1: $0^4 + \sin 0 = 0$); for $f(0) \neq 0$ the design holds $\xi$ at 0 with the "
        r"constant $\eta = -f(0)$.",
        why=r"$z = \eta + f(\xi) + k_1\xi$ vanishes at $\xi = 0$ exactly when $\eta = -f(0)$, "
        r"and $\dot\xi = f(0) + \eta$ is zero there.",
        category="further",
        notebook=_NB,
        kind="beyond",
        verdict="In the notes' coordinates (xi, z) the origin is an equilibrium and the "
        "conclusion holds; the row adds what it means for (xi, eta) when f(0) != 0.",
    ),
]
