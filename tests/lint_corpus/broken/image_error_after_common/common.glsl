// A valid Common of a few lines,
// so that an error in the Image pass
// shows that lines are counted from the Image file itself.
float sq(float x) { return x * x; }
