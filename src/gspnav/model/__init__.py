"""The physics: Earth, gravity, navigation, the vehicle and its ascent, flights and their readers, the error model, \
its derivation, influence functions and injection."""
