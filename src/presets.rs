//! Presets: the thesis parameter tables, with every omitted value chosen once.
