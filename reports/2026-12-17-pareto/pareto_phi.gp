set terminal pngcairo size 1100,850 font ',10'
set output 'pareto_phi.png'
set multiplot layout 2,2 title 'rms error of phi against CPU seconds per run (grey: every setting; red: front by measured error; blue: front by reported SE)'
set logscale xy
set xlabel 'CPU seconds per run'
set ylabel 'rms error of phi'
set key off
set title 'I=0.01 C=0 K=0.001'
plot 'pareto_phi.dat' index 0 using 1:2 with points pt 7 ps 0.5 lc rgb '#aaaaaa', '' index 1 using 1:2 with linespoints pt 7 ps 0.9 lc rgb '#c0392b', '' index 2 using 1:2 with linespoints pt 5 ps 0.7 lc rgb '#2e6da4', '' index 2 using 1:2:3 with labels offset 1.2,-0.6 font ',8' tc rgb '#2e6da4'
set title 'I=0.01 C=5 K=0.001'
plot 'pareto_phi.dat' index 3 using 1:2 with points pt 7 ps 0.5 lc rgb '#aaaaaa', '' index 4 using 1:2 with linespoints pt 7 ps 0.9 lc rgb '#c0392b', '' index 5 using 1:2 with linespoints pt 5 ps 0.7 lc rgb '#2e6da4', '' index 5 using 1:2:3 with labels offset 1.2,-0.6 font ',8' tc rgb '#2e6da4'
set title 'I=0.1 C=0 K=0.001'
plot 'pareto_phi.dat' index 6 using 1:2 with points pt 7 ps 0.5 lc rgb '#aaaaaa', '' index 7 using 1:2 with linespoints pt 7 ps 0.9 lc rgb '#c0392b', '' index 8 using 1:2 with linespoints pt 5 ps 0.7 lc rgb '#2e6da4', '' index 8 using 1:2:3 with labels offset 1.2,-0.6 font ',8' tc rgb '#2e6da4'
set title 'I=0.1 C=5 K=0.001'
plot 'pareto_phi.dat' index 9 using 1:2 with points pt 7 ps 0.5 lc rgb '#aaaaaa', '' index 10 using 1:2 with linespoints pt 7 ps 0.9 lc rgb '#c0392b', '' index 11 using 1:2 with linespoints pt 5 ps 0.7 lc rgb '#2e6da4', '' index 11 using 1:2:3 with labels offset 1.2,-0.6 font ',8' tc rgb '#2e6da4'
unset multiplot
