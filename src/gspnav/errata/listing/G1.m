%% Формирование функций влияния W (Formation of the influence functions W)
% Константы (Constants)
dt=0.06;
g=9.81518;
T0=(0:16*0.06:15.36)';
T1=0:0.06:15.36;
m1=1/3600*pi/180;
%m1=1;
m2=m1/g;
%m2=1;
m3=0.01;
%m3=1;
m4=m3*g;
%m4=1;
m5=m1/g^2;
%m5=1;
PrW=0; % Признак начальной входной информации (0 - КД, 1 - СТИ) (Flag of the initial input information (0 - KD, 1 - TMS))
% Дифференцирование и расчет разностей (Differentiation and computation of differences)
if PrW==1
    k=find(Wf(1:100,1)>=15.36, 1, 'first');
    Wf(1:k,1)=T0;
    Wf1=VRneeded(Wf(1:k,:),0:0.06:15.36);
    W=[Wf1;Wf(k+1:end,:)];
    DW=[W(2:end,1),(W(2:end,2:end)-W(1:(end-1),2:end))];
    dDW=[W(1:(end-1),1),(W(2:end,2:end)-W(1:(end-1),2:end))./dt];
else T=0:0.06:dDWf(end,1);
    dDW=VRneeded(dDWf,T);
    % Интеграл dDW (Integral of dDW)
    W(1,:)=[0,0,0,0];
    for i=2:max(size(dDW))
        W(i,:)=[dDW(i,1),W(i-1,2:end)+0.5*(dDW(i-1,2:end)+dDW(i,2:end))*dt];
    end
end
%% Интегралы (Integrals)
% Интегралы W (Integrals of W)
S(1,:)=[W(1,1),0,0,0];
S1(1,:)=[W(1,1),0,0,0];
for i=2:max(size(W))
    if i>max(size(dDW))
        break
    end
    S(i,:)=[W(i,1),S(i-1,2:end)+0.5*(W(i-1,2:end)+W(i,2:end))*dt];
    S1(i,:)=[W(i,1),S1(i-1,2:end)+0.5*(S(i-1,2:end)+S(i,2:end))*dt];
end
% Произведение W на dDW (Product of W and dDW)
B1(1,:)=[0,0,0,0];
B2(1,:)=[0,0];
B3(1,:)=[0,0,0,0,0];
%B4(1,:)=[0,0];
L1(1,:)=[0,0,0];
L2(1,:)=[0,0,0];
L3(1,:)=[0,0,0];
L11(1,:)=[0,0,0,0,0];
for i=2:max(size(W))
    if i>max(size(dDW))
        break
    end

B1(i,1)=B1(i-1,1)+0.5*(W(i-1,3)*dDW(i-1,4)+W(i,3)*dDW(i,4))*dt; %инт. Wy*dDWz (integral of Wy*dDWz)
B1(i,2)=B1(i-1,2)+0.5*(W(i-1,2)*dDW(i-1,4)+W(i,2)*dDW(i,4))*dt; %инт. Wx*dDWz (integral of Wx*dDWz)
B1(i,3)=B1(i-1,3)+0.5*(W(i-1,2)*dDW(i-1,3)+W(i,2)*dDW(i,3))*dt; %инт. Wx*dDWy (integral of Wx*dDWy)

%B4(i,1)=B4(i-1,1)+0.5*(dDW(i-1,4)*W(i-1,1)+dDW(i,4)*W(i,1))*dt; %инт. dDWz*dt (integral of dDWz*dt)

B2(i,1)=B2(i-1,1)+0.5*(dDW(i-1,2)*dDW(i-1,3)+dDW(i,2)*dDW(i,3))*dt; %инт. dDWx*dDWy (integral of dDWx*dDWy)
B2(i,2)=B2(i-1,2)+0.5*(dDW(i-1,3)*dDW(i-1,4)+dDW(i,3)*dDW(i,4))*dt; %инт. dDWy*dDWz (integral of dDWy*dDWz)

B3(i,1)=B3(i-1,1)+0.5*(dDW(i-1,2)*B2(i-1,1)+dDW(i,2)*B2(i,1))*dt; %инт. dDWx*B2(dDWx*dDWy) (integral of dDWx*B2(dDWx*dDWy))
B3(i,2)=B3(i-1,2)+0.5*(dDW(i-1,3)*B2(i-1,1)+dDW(i,3)*B2(i,1))*dt; %инт. dDWy*B2(dDWx*dDWy) (integral of dDWy*B2(dDWx*dDWy))
B3(i,3)=B3(i-1,3)+0.5*(dDW(i-1,4)*B2(i-1,1)+dDW(i,4)*B2(i,1))*dt; %инт. dDWz*B2(dDWx*dDWy) (integral of dDWz*B2(dDWx*dDWy))
B3(i,4)=B3(i-1,4)+0.5*(dDW(i-1,2)*B2(i-1,2)+dDW(i,2)*B2(i,2))*dt; %инт. dDWx*B2(dDWy*dDWz) (integral of dDWx*B2(dDWy*dDWz))
B3(i,5)=B3(i-1,5)+0.5*(dDW(i-1,3)*B2(i-1,2)+dDW(i,3)*B2(i,2))*dt; %инт. dDWy*B2(dDWy*dDWz) (integral of dDWy*B2(dDWy*dDWz))

L1(i,1)=L1(i-1,1)+0.5*(B1(i-1,1)+B1(i,1))*dt; %инт. B1(Wy*dDWz) (integral of B1(Wy*dDWz))
L1(i,2)=L1(i-1,2)+0.5*(B1(i-1,2)+B1(i,2))*dt; %инт. B1(Wx*dDWz) (integral of B1(Wx*dDWz))
L1(i,3)=L1(i-1,3)+0.5*(B1(i-1,3)+B1(i,3))*dt; %инт. B1(Wx*dDWy) (integral of B1(Wx*dDWy))

L11(i,1)=L11(i-1,1)+0.5*(B3(i-1,1)+B3(i,1))*dt; %инт. B3(dDWx*B2(dDWx*dDWy)) (integral of B3(dDWx*B2(dDWx*dDWy)))
L11(i,2)=L11(i-1,2)+0.5*(B3(i-1,2)+B3(i,2))*dt; %инт. B3(dDWy*B2(dDWx*dDWy)) (integral of B3(dDWy*B2(dDWx*dDWy)))
L11(i,3)=L11(i-1,3)+0.5*(B3(i-1,3)+B3(i,3))*dt; %инт. B3(dDWz*B2(dDWx*dDWy)) (integral of B3(dDWz*B2(dDWx*dDWy)))
L11(i,4)=L11(i-1,4)+0.5*(B3(i-1,4)+B3(i,4))*dt; %инт. B3(dDWx*B2(dDWx*dDWz)) (integral of B3(dDWx*B2(dDWx*dDWz)))
L11(i,5)=L11(i-1,5)+0.5*(B3(i-1,5)+B3(i,5))*dt; %инт. B3(dDWy*B2(dDWx*dDWz)) (integral of B3(dDWy*B2(dDWx*dDWz)))

L2(i,1)=L2(i-1,1)+0.5*(W(i-1,2)*W(i-1,4)+W(i,2)*W(i,4))*dt; %инт. Wx*Wz (integral of Wx*Wz)
L2(i,2)=L2(i-1,2)+0.5*(W(i-1,3)*W(i-1,4)+W(i,3)*W(i,4))*dt; %инт. Wy*Wz (integral of Wy*Wz)
L2(i,3)=L2(i-1,3)+0.5*(W(i-1,2)*W(i-1,3)+W(i,2)*W(i,3))*dt; %инт. Wx*Wy (integral of Wx*Wy)

L3(i,1)=L3(i-1,1)+0.5*(W(i-1,2).^2+W(i,2).^2)*dt; %инт. Wx*Wx (integral of Wx*Wx)
L3(i,2)=L3(i-1,2)+0.5*(W(i-1,3).^2+W(i,3).^2)*dt; %инт. Wy*Wy (integral of Wy*Wy)
L3(i,3)=L3(i-1,3)+0.5*(W(i-1,4).^2+W(i,4).^2)*dt; %инт. Wz*Wz (integral of Wz*Wz)

end
%B4(:,1)=-B4(:,1)*m1;
if max(size(W))>max(size(S))
    W=W(1:end-1,:);
end
    % S=S(1:end-1,:);
%% Расчет функций влияния единичной погрешности (Computation of the influence functions of a unit error)
% Негоризонт (alpha0, beta0), азимут(gamma0) (Levelling error (alpha0, beta0), azimuth (gamma0))
DW_alpha0=[-W(:,3)*m1, W(:,2)*m1, W(:,1)*0]; % DWxyz_alpha0
DW_beta0=[W(:,1)*0, -W(:,4)*m1, W(:,3)*m1]; % DWxyz_beta0
DW_gamma0=[W(:,4)*m1, W(:,1)*0, -W(:,2)*m1]; % DWxyz_gamma0
DR_alpha0=[-S(:,3)*m1, S(:,2)*m1, W(:,1)*0]; % DRxyz_alpha0
DR_beta0=[W(:,1)*0, -S(:,4)*m1, S(:,3)*m1]; % DRxyz_beta0

DR_gamma0=[S(:,4)*m1, W(:,1)*0, -S(:,2)*m1]; % DRxyz_gamma0
% Масштабный коэффициент МА (Scale factor of the PA)
DW_roX=[W(:,2)*m3, W(:,1)*0, W(:,1)*0]; % DWxyz_roX
DW_roY=[W(:,1)*0, W(:,3)*m3, W(:,1)*0]; % DWxyz_roY
DW_roZ=[W(:,1)*0, W(:,1)*0, W(:,4)*m3]; % DWxyz_roZ
DR_roX=[S(:,2)*m3, W(:,1)*0, W(:,1)*0]; % DRxyz_roX
DR_roY=[W(:,1)*0, S(:,3)*m3, W(:,1)*0]; % DRxyz_roY
DR_roZ=[W(:,1)*0, W(:,1)*0, S(:,4)*m3]; % DRxyz_roZ

% Смещение нуля МА (Zero offset of the PA)
DW_tauX=[W(:,1)*m4, W(:,1)*0, W(:,1)*0]; % DWxyz_tauX
DW_tauY=[W(:,1)*0, W(:,1)*m4, W(:,1)*0]; % DWxyz_tauY
DW_tauZ=[W(:,1)*0, W(:,1)*0, W(:,1)*m4]; % DWxyz_tauZ
DR_tauX=[(W(:,1).^2)*0.5*m4, W(:,1)*0, W(:,1)*0]; % DRxyz_tauX
DR_tauY=[W(:,1)*0, (W(:,1).^2)*0.5*m4, W(:,1)*0]; % DRxyz_tauY
DR_tauZ=[W(:,1)*0, W(:,1)*0, (W(:,1).^2)*0.5*m4]; % DRxyz_tauZ

% Выставка осей чувствительности МА (Alignment of the PA sensitive axes)
DW_delta1=[W(:,4)*m1, W(:,1)*0, W(:,1)*0]; % DWxyz_delta1
DW_delta2=[W(:,1)*0, W(:,2)*m1, W(:,1)*0]; % DWxyz_delta2
DW_delta3=[W(:,1)*0, W(:,4)*m1, W(:,1)*0]; % DWxyz_delta3
DR_delta1=[S(:,4)*m1, W(:,1)*0, W(:,1)*0]; % DRxyz_delta1
DR_delta2=[W(:,1)*0, S(:,2)*m1, W(:,1)*0]; % DRxyz_delta2
DR_delta3=[W(:,1)*0, S(:,4)*m1, W(:,1)*0]; % DRxyz_delta3

% Уход ГСП не зависящий от перегрузки (GSP drift independent of g-load)
DW_OMtauX=[W(:,1)*0, -(W(:,4).*W(:,1)-S(:,4))*m1, (W(:,3).*W(:,1)-S(:,3))*m1]; % DWxyz_OMtauX
DW_OMtauY=[(W(:,4).*W(:,1)-S(:,4))*m1, W(:,1)*0, -(W(:,2).*W(:,1)-S(:,2))*m1]; % DWxyz_OMtauY
DW_OMtauZ=[-(W(:,3).*W(:,1)-S(:,3))*m1, (W(:,2).*W(:,1)-S(:,2))*m1, W(:,1)*0]; % DWxyz_OMtauZ
DR_OMtauX=[W(:,1)*0,-(S(:,4).*W(:,1)-2*S1(:,4))*m1, (S(:,3).*W(:,1)-2*S1(:,3))*m1]; % DRxyz_OMtauX
DR_OMtauY=[(S(:,4).*W(:,1)-2*S1(:,4))*m1, W(:,1)*0, -(S(:,2).*W(:,1)-2*S1(:,2))*m1]; % DRxyz_OMtauY
DR_OMtauZ=[-(S(:,3).*W(:,1)-2*S1(:,3))*m1, (S(:,2).*W(:,1)-2*S1(:,2))*m1, W(:,1)*0]; % DRxyz_OMtauZ

% Уход ГСП зависящий от перегрузки OMro (GSP drift dependent on g-load, OMro)
DW_OMroX=[W(:,1)*0,-B1(:,2)*m2, B1(:,3)*m2]; % DWxyz_OMroX
DW_OMroY=[B1(:,1)*m2, W(:,1)*0, -(W(:,2).*W(:,3)-B1(:,3))*m2]; % DWxyz_OMroY
DW_OMroZ=[-(W(:,3).*W(:,4)-B1(:,1))*m2, (W(:,2).*W(:,4)-B1(:,2))*m2, W(:,1)*0]; % DWxyz_OMroZ
DR_OMroX=[W(:,1)*0,-L1(:,2)*m2, L1(:,3)*m2]; % DRxyz_OMroX
DR_OMroY=[L1(:,1)*m2, W(:,1)*0, -(L2(:,3)-L1(:,3))*m2]; % DRxyz_OMroY
DR_OMroZ=[-(L2(:,2)-L1(:,1))*m2, (L2(:,1)-L1(:,2))*m2, W(:,1)*0]; % DRxyz_OMroZ

% Уход ГСП зависящий от перегрузки OMeps (GSP drift dependent on g-load, OMeps)
DW_OMepsX=[W(:,1)*0,-0.5*W(:,4).^2*m2, (W(:,3).*W(:,4)-B1(:,1))*m2]; % DWxyz_OMepsX
DW_OMepsY=[0.5*W(:,4).^2*m2, W(:,1)*0, -(W(:,2).*W(:,4)-B1(:,2))*m2]; % DWxyz_OMepsY
DW_OMepsZ=[-B1(:,3)*m2, 0.5*W(:,2).^2*m2, W(:,1)*0]; % DWxyz_OMepsZ
DR_OMepsX=[W(:,1)*0,-0.5*L3(:,3)*m2, (L2(:,2)-L1(:,1))*m2]; % DRxyz_OMepsX
DR_OMepsY=[0.5*L3(:,3)*m2, W(:,1)*0, -(L2(:,1)-L1(:,2))*m2]; % DRxyz_OMepsY
DR_OMepsZ=[-L1(:,3)*m2, 0.5*L3(:,1)*m2, W(:,1)*0]; % DRxyz_OMepsZ

% Уход ГСП зависящий от перегрузки OMh (GSP drift dependent on g-load, OMh)
DW_OMhX=[W(:,1)*0,-B1(:,1)*m2, 0.5*W(:,3).^2*m2]; % DWxyz_OMhX
DW_OMhY=[B1(:,2)*m2, W(:,1)*0, -0.5*W(:,2).^2*m2]; % DWxyz_OMhY
DW_OMhZ=[-0.5*W(:,3).^2*m2, (W(:,2).*W(:,3)-B1(:,3))*m2, W(:,1)*0]; % DWxyz_OMhZ
DR_OMhX=[W(:,1)*0,-L1(:,1)*m2, 0.5*L3(:,2)*m2]; % DRxyz_OMhX
DR_OMhY=[L1(:,2)*m2, W(:,1)*0, -0.5*L3(:,1)*m2]; % DRxyz_OMhY
DR_OMhZ=[-0.5*L3(:,2)*m2, (L2(:,3)-L1(:,3))*m2, W(:,1)*0]; % DRxyz_OMhZ

% Уход ГСП зависящий от квадрата перегрузки OMnu (GSP drift dependent on the square of g-load, OMnu)
DW_OMnuX=[W(:,1)*0,-B3(:,3)*m5, B3(:,2)*m5]; % DWxyz_OMnuX
DW_OMnuY=[B3(:,3)*m5, W(:,1)*0, -B3(:,1)*m5]; % DWxyz_OMnuY
DW_OMnuZ=[-B3(:,5)*m5, B3(:,4)*m5, W(:,1)*0]; % DWxyz_OMnuZ
DR_OMnuX=[W(:,1)*0,-L11(:,3)*m5, L11(:,2)*m5]; % DRxyz_OMnuX
DR_OMnuY=[L11(:,3)*m5, W(:,1)*0, -L11(:,1)*m5]; % DRxyz_OMnuY
DR_OMnuZ=[-L11(:,5)*m5, L11(:,4)*m5, W(:,1)*0]; % DRxyz_OMnuZ

% Уход ГСП зависящий от квадрата перегрузки OMnu (GSP drift dependent on the square of g-load, OMnu)
DW_VX0=[ones(max(size(W)),1), W(:,1)*0, W(:,1)*0]; % DWxyz_OMnuX
DW_VY0=[W(:,1)*0, ones(max(size(W)),1), W(:,1)*0]; % DWxyz_OMnuY
DW_VZ0=[W(:,1)*0, W(:,1)*0, ones(max(size(W)),1)]; % DWxyz_OMnuZ
DR_VX0=[W(:,1).*ones(max(size(W)),1), W(:,1)*0, W(:,1)*0]; % DRxyz_OMnuX
DR_VY0=[W(:,1)*0, W(:,1).*ones(max(size(W)),1), W(:,1)*0]; % DRxyz_OMnuY
DR_VZ0=[W(:,1)*0, W(:,1)*0, W(:,1).*ones(max(size(W)),1)]; % DRxyz_OMnuZ
% DW_FV
DWX_FV=[W(:,1),DW_alpha0(:,1), DW_beta0(:,1), DW_gamma0(:,1), DW_delta1(:,1), DW_delta2(:,1), DW_delta3(:,1),...
        DW_OMepsX(:,1), DW_OMepsY(:,1), DW_OMepsZ(:,1), DW_OMhX(:,1), DW_OMhY(:,1), DW_OMhZ(:,1),...
        DW_OMnuX(:,1), DW_OMnuY(:,1), DW_OMnuZ(:,1), DW_OMroX(:,1), DW_OMroY(:,1), DW_OMroZ(:,1),...
        DW_OMtauX(:,1), DW_OMtauY(:,1), DW_OMtauZ(:,1), DW_roX(:,1), DW_roY(:,1), DW_roZ(:,1),...
        DW_tauX(:,1), DW_tauY(:,1), DW_tauZ(:,1), DW_VX0(:,1), DW_VY0(:,1), DW_VZ0(:,1)];
DWY_FV=[W(:,1),DW_alpha0(:,2), DW_beta0(:,2), DW_gamma0(:,2), DW_delta1(:,2), DW_delta2(:,2), DW_delta3(:,2),...
        DW_OMepsX(:,2), DW_OMepsY(:,2), DW_OMepsZ(:,2), DW_OMhX(:,2), DW_OMhY(:,2), DW_OMhZ(:,2),...
        DW_OMnuX(:,2), DW_OMnuY(:,2), DW_OMnuZ(:,2), DW_OMroX(:,2), DW_OMroY(:,2), DW_OMroZ(:,2),...
        DW_OMtauX(:,2), DW_OMtauY(:,2), DW_OMtauZ(:,2), DW_roX(:,2), DW_roY(:,2), DW_roZ(:,2),...
        DW_tauX(:,2), DW_tauY(:,2), DW_tauZ(:,2), DW_VX0(:,2), DW_VY0(:,2), DW_VZ0(:,2)];
DWZ_FV=[W(:,1),DW_alpha0(:,3), DW_beta0(:,3), DW_gamma0(:,3), DW_delta1(:,3), DW_delta2(:,3), DW_delta3(:,3),...
        DW_OMepsX(:,3), DW_OMepsY(:,3), DW_OMepsZ(:,3), DW_OMhX(:,3), DW_OMhY(:,3), DW_OMhZ(:,3),...
        DW_OMnuX(:,3), DW_OMnuY(:,3), DW_OMnuZ(:,3), DW_OMroX(:,3), DW_OMroY(:,3), DW_OMroZ(:,3),...
        DW_OMtauX(:,3), DW_OMtauY(:,3), DW_OMtauZ(:,3), DW_roX(:,3), DW_roY(:,3), DW_roZ(:,3),...
        DW_tauX(:,3), DW_tauY(:,3), DW_tauZ(:,3), DW_VX0(:,3), DW_VY0(:,3), DW_VZ0(:,3)];
% DR_FV
DRX_FV=[W(:,1), DR_alpha0(:,1), DR_beta0(:,1), DR_gamma0(:,1), DR_delta1(:,1), DR_delta2(:,1), DR_delta3(:,1),...
        DR_OMepsX(:,1), DR_OMepsY(:,1), DR_OMepsZ(:,1), DR_OMhX(:,1), DR_OMhY(:,1), DR_OMhZ(:,1),...

DR_OMnuX(:,1), DR_OMnuY(:,1), DR_OMnuZ(:,1), DR_OMroX(:,1), DR_OMroY(:,1), DR_OMroZ(:,1),...
        DR_OMtauX(:,1), DR_OMtauY(:,1), DR_OMtauZ(:,1), DR_roX(:,1), DR_roY(:,1), DR_roZ(:,1),...
        DR_tauX(:,1), DR_tauY(:,1), DR_tauZ(:,1), DR_VX0(:,1), DR_VY0(:,1), DR_VZ0(:,1)];
DRY_FV=[W(:,1), DR_alpha0(:,2), DR_beta0(:,2), DR_gamma0(:,2), DR_delta1(:,2), DR_delta2(:,2), DR_delta3(:,2),...
        DR_OMepsX(:,2), DR_OMepsY(:,2), DR_OMepsZ(:,2), DR_OMhX(:,2), DR_OMhY(:,2), DR_OMhZ(:,2),...
        DR_OMnuX(:,2), DR_OMnuY(:,2), DR_OMnuZ(:,2), DR_OMroX(:,2), DR_OMroY(:,2), DR_OMroZ(:,2),...
DR_OMtauX(:,2), DR_OMtauY(:,2), DR_OMtauZ(:,2), DR_roX(:,2), DR_roY(:,2), DR_roZ(:,2), ...
DR_tauX(:,2), DR_tauY(:,2), DR_tauZ(:,2), DR_VX0(:,2), DR_VY0(:,2), DR_VZ0(:,2)];
DRZ_FV=[W(:,1), DR_alpha0(:,3), DR_beta0(:,3), DR_gamma0(:,3), DR_delta1(:,3), DR_delta2(:,3), DR_delta3(:,3), ...
DR_OMepsX(:,3), DR_OMepsY(:,3), DR_OMepsZ(:,3), DR_OMhX(:,3), DR_OMhY(:,3), DR_OMhZ(:,3), ...
DR_OMnuX(:,3), DR_OMnuY(:,3), DR_OMnuZ(:,3), DR_OMroX(:,3), DR_OMroY(:,3), DR_OMroZ(:,3), ...
DR_OMtauX(:,3), DR_OMtauY(:,3), DR_OMtauZ(:,3), DR_roX(:,3), DR_roY(:,3), DR_roZ(:,3), ...
DR_tauX(:,3), DR_tauY(:,3), DR_tauZ(:,3), DR_VX0(:,3), DR_VY0(:,3), DR_VZ0(:,3)];
