set terminal pngcairo size 900,640
set output 'collapse.png'
set logscale x
set xlabel 'W = sqrt(2 w0/(P d^2)) / I'
set ylabel 'g = mu / mu_d(I)'
set key top left
set yrange [0:3.3983705424636916]
set title 'Adhesion laws at matched C and W (mu_d at the paper constants)'
b = 0.527; I1 = 0.062
plot 'collapse.dat' index 0 using 1:2:3 with yerrorbars pt 7 ps 1.3 title 'constant-K1e-3', \
     'collapse.dat' index 1 using 1:2:3 with yerrorbars pt 5 ps 1.3 title 'dmt-K2.5e-4', \
     'collapse.dat' index 2 using 1:2:3 with yerrorbars pt 9 ps 1.3 title 'jkr-K2.5e-4', \
     'collapse.dat' index 3 using 1:2:3 with yerrorbars pt 13 ps 1.3 title 'capillary-K2.5e-4', \
     1 + b * x / (1 + I1 / 0.01) with lines dt 2 lc 'gray' title 'paper g at I = 0.01', \
     1 + b * x / (1 + I1 / 0.05) with lines dt 2 lc 'gray' title 'paper g at I = 0.05', \
     1 + b * x / (1 + I1 / 0.3) with lines dt 2 lc 'gray' title 'paper g at I = 0.3'
