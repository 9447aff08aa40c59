"""MuJoCo contact-physics replica of a four-mecanum-wheeled vehicle base."""
