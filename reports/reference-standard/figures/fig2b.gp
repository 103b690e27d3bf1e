# Fig. 2b: friction at the lowest I against C, linear fit
# re-render: cd figures && gnuplot fig2b.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2b.png'
set title "Fig. 2b:\nfriction at the lowest I against C, linear fit (K = 0.001)" noenhanced
set xlabel 'C' noenhanced
set ylabel 'mu(I_min)' noenhanced
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig2b.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'DEM', \
     'fig2b.law.dat' index 0 using 1:2 with lines lc 1 lw 2 title 'fit: qs_a + qs_s C', \
     'fig2b.law.dat' index 1 using 1:2 with lines lc 1 dt 2 title 'paper: qs_a + qs_s C'
