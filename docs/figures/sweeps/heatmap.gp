# Heat maps of the design study (docs/sweeps.md): gnuplot -e "csv='FILE'" heatmap.gp
set terminal pngcairo size 720,540 font ",11"
set datafile separator ","
set key off
set xlabel "wavelength lambda [m]"
set ylabel "amplitude alpha_3 [1/m]"
set xrange [0.39:3.11]
set yrange [0.1:2.1]
set palette rgbformulae 33,13,10
set output "speed.png"
set title "forward speed [m/s], 10 s propulsion run, paper body"
set cblabel "m/s"
plot csv using (column("gait.wavelength")):(column("gait.alpha[2]")):(column("metrics.forward_speed")) with image, \
     '+' using (1):(1) with points pt 7 ps 1.5 lc rgb "white"
set output "cot.png"
set title "cost of transport (positive work / (m g distance))"
set cblabel ""
plot csv using (column("gait.wavelength")):(column("gait.alpha[2]")):(column("metrics.cost_of_transport")) with image, \
     '+' using (1):(1) with points pt 7 ps 1.5 lc rgb "white"
set output "torque.png"
set title "peak torque |M3| [N m]"
set cblabel "N m"
plot csv using (column("gait.wavelength")):(column("gait.alpha[2]")):(column("metrics.torque.M3.peak")) with image, \
     '+' using (1):(1) with points pt 7 ps 1.5 lc rgb "white"
