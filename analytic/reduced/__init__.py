"""The reduced (3-DOF) Lin & Shih model: Eq. (1) kinematics, Eq. (2) dynamics in its printed
and corrected forms, batched RK4 integration, energy books and a steppable plant."""
