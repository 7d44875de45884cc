# The second independent F0 reference of tests/features_test.cpp: Praat's autocorrelation pitch
# (To Pitch, its standard settings) read at t * 10 ms, the instant of our feature row t.
# usage: praat_nogui --run praat_pitch.praat IN.wav OUT.txt FLOOR CEILING
# OUT receives one value per line, in Hz, 0 where Praat calls the frame unvoiced.
form Pitch at 10 ms steps
  sentence in
  sentence out
  real floor 60
  real ceiling 500
endform
Read from file: in$
duration = Get total duration
To Pitch: 0.01, floor, ceiling
frames = floor(duration / 0.01) + 1
text$ = ""
for t from 0 to frames - 1
  value = Get value at time: t * 0.01, "Hertz", "nearest"
  if value = undefined
    value = 0
  endif
  text$ = text$ + fixed$(value, 3) + newline$
endfor
writeFile: out$, text$
