# Fig. 5b: force fluctuation F against acceleration fluctuation A per C (paper: F = F0(C) + kappa A)
# re-render: cd figures && gnuplot fig5b.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig5b.png'
set title "Fig. 5b:\nforce fluctuation F against acceleration fluctuation A per C (paper: F =\nF0(C) + kappa A) (K = 0.001)" noenhanced
set xlabel 'A' noenhanced
set ylabel 'F' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig5b.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig5b.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig5b.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig5b.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig5b.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig5b.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10'
